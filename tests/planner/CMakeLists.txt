# Planner tests: intake and check here; each stage's tests in the folder of the same name.
flexcast_gtest(planner_intake_tests
  SOURCES
    helpers/test_meshes.cpp
    helpers/tool_runner.cpp
    io/mesh_reader_test.cpp
    io/mesh_writer_test.cpp
    io/cut_layout_test.cpp
    check/mesh_check_test.cpp
    check/shared_meshes_test.cpp
    geometry/exact_predicates_test.cpp
    mesh/surface_mesh_test.cpp
    units_test.cpp
    cli/check_command_test.cpp
    cli/check_json_contract_test.cpp
    cli/help_test.cpp
  LIBS flexcast_planner lib3mf::lib3mf)
add_dependencies(planner_intake_tests flexmold)

foreach(stage render extraction patchgen unfolder moldgen supportgen recipe repair report pipeline shapes
        fuzz)
  add_subdirectory(${stage})
endforeach()
