# libFuzzer target for the mesh readers, built with clang (the rest of the project builds with the
# default compiler), and a short smoke run in the test suite.
find_program(FLEXCAST_CLANGXX NAMES clang++-14 clang++ REQUIRED)
set(fuzzer ${CMAKE_CURRENT_BINARY_DIR}/fuzz_mesh_readers.bin)
add_custom_command(
  OUTPUT ${fuzzer}
  COMMAND ${FLEXCAST_CLANGXX} -std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined
          -fno-sanitize-recover=undefined -I${PROJECT_SOURCE_DIR} -isystem /usr/include/eigen3
          -isystem ${LIB3MF_INCLUDE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_mesh_readers.cpp
          ${FLEXCAST_MESH_READER_SOURCES} ${LIB3MF_LIBRARY} -o ${fuzzer}
  DEPENDS fuzz_mesh_readers.cpp ${FLEXCAST_MESH_READER_SOURCES}
  COMMENT "Building the mesh-reader fuzzer with clang"
  VERBATIM)
add_custom_target(fuzz_mesh_readers_fuzzer ALL DEPENDS ${fuzzer})

# Smoke run: 30 s from the bundled seeds (the fuzzer writes new inputs into a scratch corpus).
add_test(NAME FuzzMeshReaders.smoke
         COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=detect_leaks=1
                 sh -c "rm -rf corpus && mkdir corpus && cp ${CMAKE_CURRENT_SOURCE_DIR}/seeds/* corpus/ && ${fuzzer} -max_total_time=30 -timeout=10 -rss_limit_mb=2048 -seed=1 -print_final_stats=1 corpus"
         WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
# It keeps a core busy for 30 s: it holds the timing lock (tests/CMakeLists.txt).
set_tests_properties(FuzzMeshReaders.smoke PROPERTIES TIMEOUT 180
                                                      RESOURCE_LOCK ${FLEXCAST_TIMING_LOCK})
