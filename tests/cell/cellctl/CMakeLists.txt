# cellctl tests: the dry run against hand-computed timelines, and the cellctl binary driving an
# API server (in-test MiniCell) and the real celld --sim (these hold the cell_hil lock).
flexcast_gtest(cell_dry_run_test SOURCES dry_run_test.cpp LIBS flexcast_cell_dry_run)
flexcast_gtest(cellctl_verbs_test SOURCES cellctl_test.cpp LIBS flexcast_test_mini_cell
               TIMING_LOCK TIMEOUT 120 DEPENDS cellctl)
flexcast_gtest(cellctl_celld_e2e_test SOURCES cellctl_celld_e2e_test.cpp LIBS flexcast_cellctl
               TIMING_LOCK TIMEOUT 300 DEPENDS cellctl celld cellsim)
