# Driver tests, one folder per driver folder (serial, modbus, printer, dispenser, tilt, cellio)
# and the cross-device helpers at the top: unit tests over real ptys (openpty) and sockets, and
# hardware-in-the-loop tests against cellsim. Suites are named Drivers* (ctest -R Drivers).
# All of them wait on wall-clock timeouts, so all hold the timing lock (tests/CMakeLists.txt).

# flexcast_driver_gtest(NAME SOURCES ... LIBS ...): a driver unit test, holding the timing lock.
function(flexcast_driver_gtest name)
  flexcast_gtest(${name} ${ARGN} TIMING_LOCK)
endfunction()

# Hardware-in-the-loop: the real cellsim binary of this build tree. Like flexcast_driver_gtest,
# and cellsim is built first.
function(flexcast_hil_gtest name)
  flexcast_gtest(${name} ${ARGN} TIMING_LOCK DEPENDS cellsim)
endfunction()

# serial/
flexcast_driver_gtest(drivers_serial_link_test
                      SOURCES serial/serial_link_test.cpp helpers/tty_speed.cpp
                      LIBS flexcast_drivers util)
flexcast_driver_gtest(drivers_serial_ports_test SOURCES serial/serial_ports_test.cpp
                      LIBS flexcast_drivers util)
# modbus/
flexcast_driver_gtest(drivers_modbus_bus_test SOURCES modbus/modbus_bus_test.cpp
                      LIBS flexcast_drivers PkgConfig::MODBUS util)
flexcast_hil_gtest(drivers_shared_rtu_line_hil_test SOURCES modbus/shared_rtu_line_hil_test.cpp
                   LIBS flexcast_drivers nlohmann_json::nlohmann_json)
# printer/
flexcast_driver_gtest(drivers_marlin_host_test SOURCES printer/marlin_host_test.cpp
                      LIBS flexcast_drivers util)
flexcast_driver_gtest(drivers_gcode_job_test SOURCES printer/gcode_job_test.cpp
                      LIBS flexcast_drivers)
flexcast_hil_gtest(drivers_marlin_host_hil_test SOURCES printer/marlin_host_hil_test.cpp
                   LIBS flexcast_drivers nlohmann_json::nlohmann_json)
# dispenser/
flexcast_hil_gtest(drivers_modbus_dispenser_hil_test SOURCES dispenser/modbus_dispenser_hil_test.cpp
                   LIBS flexcast_drivers nlohmann_json::nlohmann_json)
flexcast_hil_gtest(drivers_modbus_dispenser_link_hil_test
                   SOURCES dispenser/modbus_dispenser_link_hil_test.cpp
                   LIBS flexcast_drivers nlohmann_json::nlohmann_json)
# tilt/
flexcast_hil_gtest(drivers_modbus_tilt_table_hil_test SOURCES tilt/modbus_tilt_table_hil_test.cpp
                   LIBS flexcast_drivers nlohmann_json::nlohmann_json)
# cellio/
flexcast_hil_gtest(drivers_cellio_test SOURCES cellio/cellio_test.cpp
                   LIBS flexcast_drivers nlohmann_json::nlohmann_json util)
add_dependencies(drivers_cellio_test cellio)
flexcast_hil_gtest(drivers_cellio_first_use_test SOURCES cellio/cellio_first_use_test.cpp
                   LIBS flexcast_drivers nlohmann_json::nlohmann_json)
add_dependencies(drivers_cellio_first_use_test cellio cellsim celld cellctl flexmold)
# the cross-device helpers: emergency_stop, device_clock, cell_watch
flexcast_hil_gtest(drivers_emergency_stop_hil_test SOURCES emergency_stop_hil_test.cpp
                   LIBS flexcast_drivers nlohmann_json::nlohmann_json)
flexcast_hil_gtest(drivers_device_clock_hil_test SOURCES device_clock_hil_test.cpp
                   LIBS flexcast_drivers nlohmann_json::nlohmann_json)
flexcast_hil_gtest(drivers_cell_watch_hil_test SOURCES cell_watch_hil_test.cpp
                   LIBS flexcast_drivers nlohmann_json::nlohmann_json)
