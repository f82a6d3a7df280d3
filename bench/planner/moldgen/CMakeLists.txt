# MoldGen + SupportGen at full size (bunny at 120 mm, 0.25 mm voxels): run by hand, never by ctest.
add_executable(moldgen_bench moldgen_bench.cpp ${PROJECT_SOURCE_DIR}/tests/planner/moldgen/mold_test_support.cpp
               ${PROJECT_SOURCE_DIR}/tests/planner/helpers/test_meshes.cpp)
target_include_directories(moldgen_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(moldgen_bench PRIVATE flexcast_supportgen flexcast_moldgen flexcast_planner)
target_compile_definitions(moldgen_bench PRIVATE FLEXCAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# MoldGen's self-check and the tests' independent cut probe on a real layout (issue 23).
add_executable(moldgen_probe moldgen_probe.cpp ${PROJECT_SOURCE_DIR}/tests/planner/moldgen/mold_test_support.cpp
               ${PROJECT_SOURCE_DIR}/tests/planner/helpers/test_meshes.cpp)
target_include_directories(moldgen_probe PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(moldgen_probe PRIVATE flexcast_moldgen flexcast_planner)
target_compile_definitions(moldgen_probe PRIVATE FLEXCAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Lean mold meshes (issue 18): MoldGen at one adaptivity against the full-resolution mold.
add_executable(lean_mold_bench lean_mold_bench.cpp ${PROJECT_SOURCE_DIR}/tests/planner/moldgen/mold_test_support.cpp
               ${PROJECT_SOURCE_DIR}/tests/planner/helpers/test_meshes.cpp)
target_include_directories(lean_mold_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(lean_mold_bench PRIVATE flexcast_moldgen flexcast_planner)
target_compile_definitions(lean_mold_bench PRIVATE FLEXCAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
