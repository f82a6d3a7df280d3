# drivers/: one interface per device plus its real implementation (serial link, Modbus bus,
# printer, dispenser, tilt table) and the `cellio` commissioning console. See ../shared/DESIGN.md.
add_library(flexcast_drivers STATIC
    device.cpp
    device_clock.cpp
    json_file.cpp
    serial/custom_baud.cpp
    serial/serial_ports.cpp
    serial/serial_link.cpp
    modbus/modbus_bus.cpp
    printer/gcode_job.cpp
    printer/marlin_host.cpp
    dispenser/modbus_dispenser.cpp
    tilt/modbus_tilt_table.cpp
    emergency_stop.cpp
    cell_watch.cpp)
target_include_directories(flexcast_drivers PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flexcast_drivers
    PUBLIC flexcast_firmware_protocols Boost::headers Threads::Threads
    PRIVATE PkgConfig::SERIALPORT PkgConfig::MODBUS nlohmann_json::nlohmann_json)

# cellio: the device console (drivers/README.md).
add_executable(cellio
    cellio/cellio.cpp
    cellio/cellio_common.cpp
    cellio/cellio_estop.cpp
    cellio/cellio_modbus.cpp
    cellio/cellio_ports.cpp
    cellio/cellio_printer.cpp
    cellio/cellio_main.cpp)
target_link_libraries(cellio PRIVATE flexcast_drivers nlohmann_json::nlohmann_json)
