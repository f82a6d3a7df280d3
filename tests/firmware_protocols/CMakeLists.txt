# firmware_protocols tests: the codecs (text scripts where they fit) and the published tables.
# Named proto_* so `ctest -R proto_` selects them.
flexcast_gtest(proto_tests
               SOURCES marlin/line_framing_test.cpp
                       marlin/response_parser_test.cpp
                       marlin/send_window_test.cpp
                       modbus/register_map_test.cpp
                       modbus/rtu_frame_test.cpp
               LIBS flexcast_firmware_protocols
               PREFIX proto_
               TIMEOUT 120)
