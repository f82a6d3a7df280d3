# sim tests: the device models at fixed time steps (every fault key included), and the running
# cellsim against independent peers: Printrun's printcore and a pymodbus client.
flexcast_gtest(sim_tests
               SOURCES fault_spec_test.cpp
                       printer/marlin_printer_test.cpp
                       printer/printer_script_test.cpp
                       printer/send_window_against_printer_test.cpp
                       modbus/resin_dispenser_test.cpp
                       modbus/tilt_table_test.cpp
                       modbus/modbus_device_test.cpp
               LIBS flexcast_sim
               PREFIX sim_
               TIMEOUT 120)

find_program(FLEXCAST_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
add_test(NAME sim_printcore_peer
         COMMAND ${FLEXCAST_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/peers/printcore_peer_test.py
                 $<TARGET_FILE:cellsim>)
add_test(NAME sim_pymodbus_peer
         COMMAND ${FLEXCAST_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/peers/pymodbus_peer_test.py
                 $<TARGET_FILE:cellsim> ${PROJECT_SOURCE_DIR}/firmware_protocols/modbus)
add_test(NAME sim_cellsim_cli
         COMMAND ${FLEXCAST_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/peers/cellsim_cli_test.py
                 $<TARGET_FILE:cellsim>)
# They run cellsim against wall-clock timeouts: they hold the timing lock (tests/CMakeLists.txt).
set_tests_properties(sim_printcore_peer sim_pymodbus_peer sim_cellsim_cli
                     PROPERTIES TIMEOUT 120 RESOURCE_LOCK ${FLEXCAST_TIMING_LOCK})
