flexcast_gtest(unfold_tests
  SOURCES ../helpers/test_meshes.cpp ../helpers/tool_runner.cpp unfold_layouts.cpp cut_graph_test.cpp unfolder_test.cpp
    simulation_proxy_test.cpp simulation_resolution_test.cpp feasibility_gate_test.cpp
    layout_verification_test.cpp cut_smoothing_test.cpp
  LIBS flexcast_unfolder flexcast_patchgen flexcast_repair)
add_dependencies(unfold_tests flexmold)
