# firmware_protocols tests: the codecs (text scripts where they fit) and the published tables.
# Like flexcast_gtest, plus a TEST_PREFIX so `ctest -R proto_` selects them.
add_executable(proto_tests
    marlin/line_framing_test.cpp
    marlin/response_parser_test.cpp
    marlin/send_window_test.cpp
    modbus/register_map_test.cpp
    modbus/rtu_frame_test.cpp)
target_link_libraries(proto_tests PRIVATE flexcast_firmware_protocols GTest::gtest_main GTest::gmock)
target_include_directories(proto_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(proto_tests PRIVATE FLEXCAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                               FLEXCAST_BUILD_DIR="${PROJECT_BINARY_DIR}")
gtest_discover_tests(proto_tests TEST_PREFIX "proto_" DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)
