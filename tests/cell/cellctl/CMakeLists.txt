# cellctl tests: the dry run against hand-computed timelines, and the cellctl binary driving an
# API server (in-test MiniCell) and the real celld --sim (these hold the cell_hil lock).
flexcast_gtest(cell_dry_run_test SOURCES dry_run_test.cpp LIBS flexcast_cell_dry_run)
add_executable(cellctl_verbs_test cellctl_test.cpp)
target_link_libraries(cellctl_verbs_test PRIVATE flexcast_test_mini_cell GTest::gtest_main)
target_compile_definitions(cellctl_verbs_test PRIVATE FLEXCAST_BUILD_DIR="${PROJECT_BINARY_DIR}")
add_dependencies(cellctl_verbs_test cellctl)
gtest_discover_tests(cellctl_verbs_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120 RESOURCE_LOCK cell_hil)
add_executable(cellctl_celld_e2e_test cellctl_celld_e2e_test.cpp)
target_link_libraries(cellctl_celld_e2e_test PRIVATE flexcast_cellctl GTest::gtest_main)
target_include_directories(cellctl_celld_e2e_test PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(cellctl_celld_e2e_test PRIVATE FLEXCAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                          FLEXCAST_BUILD_DIR="${PROJECT_BINARY_DIR}")
add_dependencies(cellctl_celld_e2e_test cellctl celld cellsim)
gtest_discover_tests(cellctl_celld_e2e_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 RESOURCE_LOCK cell_hil)
