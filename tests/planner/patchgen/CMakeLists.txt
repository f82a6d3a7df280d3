# PatchGen tests (suites named Layout*).
flexcast_gtest(layout_tests
  SOURCES
    ../helpers/test_meshes.cpp
    patch_topology_test.cpp
    patchgen_test.cpp
  LIBS flexcast_patchgen)
