# cellctl tests: the dry run against hand-computed timelines, and the cellctl binary driving an
# API server (in-test MiniCell) and the real celld --sim (these hold the cell_hil lock).
flexcast_gtest(cell_dry_run_test SOURCES dry_run_test.cpp LIBS flexcast_cell_dry_run)
