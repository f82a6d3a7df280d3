# Driver benches (never run by ctest): Modbus RTU transaction rate vs the frame-time limit,
# e-stop latency of the simulated cell, bus load and stop latency on one shared RTU line; stream_throughput.py compares `cellio printer stream`
# with Printrun's printcore on the same file and simulator.
foreach(bench modbus_rtu_rate estop_latency shared_line)
  add_executable(bench_drivers_${bench} ${bench}_bench.cpp)
  target_link_libraries(bench_drivers_${bench} PRIVATE flexcast_drivers PkgConfig::MODBUS nlohmann_json::nlohmann_json util)
  target_include_directories(bench_drivers_${bench} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(bench_drivers_${bench} PRIVATE FLEXCAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                            FLEXCAST_BUILD_DIR="${PROJECT_BINARY_DIR}")
endforeach()
add_dependencies(bench_drivers_estop_latency cellsim)
add_dependencies(bench_drivers_shared_line cellsim)
