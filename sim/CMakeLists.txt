# sim/: the simulated workcell devices speaking the real wire protocols (printer on a pty, Modbus
# TCP for the dispenser and tilt table), with physical models, a time scale and seeded faults.
# Tool: cellsim.
add_library(flexcast_sim STATIC
    fault_spec.cpp
    raw_pty.cpp
    pty_wire_reader.cpp
    printer/marlin_printer.cpp
    printer/printer_port.cpp
    modbus/modbus_device.cpp
    modbus/resin_dispenser.cpp
    modbus/tilt_table.cpp
    modbus/modbus_tcp_server.cpp
    modbus/modbus_rtu_server.cpp)
target_include_directories(flexcast_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flexcast_sim
    PUBLIC flexcast_firmware_protocols Boost::headers PkgConfig::MODBUS Threads::Threads
    PRIVATE nlohmann_json::nlohmann_json)

add_executable(cellsim cellsim_main.cpp)
target_link_libraries(cellsim PRIVATE flexcast_sim nlohmann_json::nlohmann_json)
