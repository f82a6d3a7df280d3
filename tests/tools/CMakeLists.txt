# The repository's scripts, run as a user runs them.

# `./flexcast demo` at a small size (one replica, one mold, a 50-line support, planned coarser)
# on the bundled sample: the plan, celld on the simulated cell, and the summary. It plans and runs
# a cell, so it holds the timing lock.
add_test(NAME tools_demo_smoke
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/demo_smoke_test.sh ${PROJECT_BINARY_DIR})
set_tests_properties(tools_demo_smoke PROPERTIES TIMEOUT 900 RESOURCE_LOCK ${FLEXCAST_TIMING_LOCK})

# clang-format --dry-run -Werror over every C++ file, so the tree stays formatted.
add_test(NAME tools_clang_format
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/format_check.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(tools_clang_format PROPERTIES TIMEOUT 300)
