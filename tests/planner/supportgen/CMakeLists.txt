flexcast_gtest(planner_support_tests
  SOURCES
    ../helpers/test_meshes.cpp
    ../moldgen/mold_test_support.cpp
    support_generator_test.cpp
  LIBS flexcast_supportgen flexcast_moldgen flexcast_planner)
add_dependencies(planner_support_tests flexmold)
