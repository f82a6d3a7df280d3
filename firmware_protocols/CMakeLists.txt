# firmware_protocols/: pure wire codecs (no I/O) shared by drivers/ and sim/: Marlin G-code framing,
# response parsing and resend bookkeeping; Modbus register maps of the dispenser and tilt table.
add_library(flexcast_firmware_protocols STATIC
    marlin/line_framing.cpp
    marlin/response_parser.cpp
    marlin/send_window.cpp
    modbus/register_map.cpp
    modbus/rtu_frame.cpp)
target_include_directories(flexcast_firmware_protocols PUBLIC ${PROJECT_SOURCE_DIR})

# register_tables: prints the published register tables (modbus/*.csv are its output; a test
# checks they agree with the constexpr tables).
add_executable(register_tables modbus/register_tables_main.cpp)
target_link_libraries(register_tables PRIVATE flexcast_firmware_protocols)
