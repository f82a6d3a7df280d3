flexcast_gtest(planner_support_tests
  SOURCES
    ../helpers/test_meshes.cpp
    ../mold/mold_test_support.cpp
    printable_fill_test.cpp
    support_generator_test.cpp
  LIBS flexcast_support flexcast_mold flexcast_planner)
add_dependencies(planner_support_tests flexmold)
