# PatchGen benchmark on every shared mesh (run by hand): time, patches, removability.
add_executable(layout_bench layout_bench.cpp)
target_link_libraries(layout_bench PRIVATE flexcast_patchgen benchmark::benchmark)
target_compile_definitions(layout_bench PRIVATE FLEXCAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
