# Cell benches (never run by ctest): API latency at 100 requests/s with the event stream open,
# against the real ApiServer over an in-process MiniCell, or a running celld (--port, --token-file).
add_executable(bench_cell_api_latency api_latency_bench.cpp)
target_link_libraries(bench_cell_api_latency PRIVATE flexcast_test_mini_cell)
