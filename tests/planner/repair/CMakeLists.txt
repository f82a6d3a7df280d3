# `flexmold repair`: the library on meshes built in code, the command on files (and on the
# defective development meshes when ../shared exists).
flexcast_gtest(repair_tests
  SOURCES ../helpers/test_meshes.cpp ../helpers/tool_runner.cpp repair_mesh_test.cpp repair_command_test.cpp
  LIBS flexcast_repair flexcast_planner)
add_dependencies(repair_tests flexmold)
