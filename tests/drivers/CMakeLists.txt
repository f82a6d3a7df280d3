# Driver tests: unit tests over real ptys (openpty) and sockets, and hardware-in-the-loop tests
# against cellsim. Suites are named Drivers* (ctest -R Drivers).
flexcast_gtest(drivers_serial_link_test SOURCES serial_link_test.cpp LIBS flexcast_drivers util)
flexcast_gtest(drivers_modbus_bus_test SOURCES modbus_bus_test.cpp LIBS flexcast_drivers PkgConfig::MODBUS util)

# Hardware-in-the-loop: the real cellsim binary of this build tree. Like flexcast_gtest, and
# every test holds the `cell_hil` resource lock so two simulated cells never share the machine.
function(flexcast_hil_gtest name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main GTest::gmock)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE FLEXCAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             FLEXCAST_BUILD_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                       PROPERTIES TIMEOUT 900 RESOURCE_LOCK cell_hil)
  add_dependencies(${name} cellsim)
endfunction()

flexcast_hil_gtest(drivers_marlin_host_hil_test SOURCES marlin_host_hil_test.cpp
                   LIBS flexcast_drivers nlohmann_json::nlohmann_json)
flexcast_gtest(drivers_marlin_host_test SOURCES marlin_host_test.cpp LIBS flexcast_drivers util)
flexcast_hil_gtest(drivers_modbus_devices_hil_test SOURCES modbus_devices_hil_test.cpp
                   LIBS flexcast_drivers nlohmann_json::nlohmann_json)
flexcast_hil_gtest(drivers_emergency_stop_hil_test SOURCES emergency_stop_hil_test.cpp
                   LIBS flexcast_drivers nlohmann_json::nlohmann_json)
flexcast_hil_gtest(drivers_cellio_test SOURCES cellio_test.cpp
                   LIBS flexcast_drivers nlohmann_json::nlohmann_json util)
add_dependencies(drivers_cellio_test cellio)
flexcast_hil_gtest(drivers_modbus_dispenser_hil_test SOURCES modbus_dispenser_hil_test.cpp
                   LIBS flexcast_drivers nlohmann_json::nlohmann_json)
flexcast_hil_gtest(drivers_shared_rtu_line_hil_test SOURCES shared_rtu_line_hil_test.cpp
                   LIBS flexcast_drivers nlohmann_json::nlohmann_json)
flexcast_hil_gtest(drivers_device_clock_hil_test SOURCES device_clock_hil_test.cpp
                   LIBS flexcast_drivers nlohmann_json::nlohmann_json)
flexcast_hil_gtest(drivers_cell_watch_hil_test SOURCES cell_watch_hil_test.cpp
                   LIBS flexcast_drivers nlohmann_json::nlohmann_json)
