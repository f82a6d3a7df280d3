# SupportGen on a real mold, sliced with the shipped profile (issue 18): run by hand, never by ctest.
add_executable(supportgen_bench supportgen_bench.cpp)
target_link_libraries(supportgen_bench PRIVATE flexcast_supportgen flexcast_render flexcast_moldgen flexcast_planner)
