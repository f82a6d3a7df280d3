# Extraction simulation tests (suites named Simulation*).
flexcast_gtest(simulation_tests
  SOURCES
    ../helpers/test_meshes.cpp
    principal_stretch_test.cpp
    extraction_cast_test.cpp
    mold_piece_test.cpp
    extraction_simulation_test.cpp
    geodesic_heat_test.cpp
    ldlt3_solver_test.cpp
    labelled_remesh_test.cpp
  LIBS flexcast_extraction TBB::tbb)
