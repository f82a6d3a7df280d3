# Extraction simulation benchmarks (run by hand): one evaluation of a 2,000-vertex piece on a
# 30K-triangle cast, and the time of one projective-dynamics iteration against vertex count.
# The icosphere comes from the tests' mesh helpers.
add_executable(simulation_bench simulation_bench.cpp ${PROJECT_SOURCE_DIR}/tests/planner/helpers/test_meshes.cpp)
target_include_directories(simulation_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(simulation_bench PRIVATE flexcast_patchgen flexcast_extraction benchmark::benchmark)
target_compile_definitions(simulation_bench PRIVATE FLEXCAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
