flexcast_gtest(planner_mold_tests
  SOURCES
    ../helpers/test_meshes.cpp
    mold_test_support.cpp
    vent_planner_test.cpp
    mold_generator_test.cpp
    mold_cuts_test.cpp
    lean_mesh_test.cpp
    adaptive_mold_mesh_test.cpp
    moldgen_command_test.cpp
  LIBS flexcast_moldgen flexcast_planner)
add_dependencies(planner_mold_tests flexmold)
flexcast_gtest(planner_mold_pieces_tests
  SOURCES ../helpers/test_meshes.cpp mold_test_support.cpp mold_pieces_test.cpp
  LIBS flexcast_moldgen flexcast_unfolder flexcast_repair flexcast_planner)
