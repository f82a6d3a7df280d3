# Cell tests: unit tests of the configuration, journal, batch model and schedule, and
# hardware-in-the-loop tests of celld's controller against cellsim (suites Cell*; the HIL ones
# share the cell_hil resource lock). tests/cell/api and tests/cell/cellctl belong to the API.
function(cell_test name)
  flexcast_gtest(${name} SOURCES ${name}.cpp LIBS flexcast_cell)
endfunction()

# A HIL test runs the real cellsim; they hold the cell_hil lock so they never overlap. The
# 200-replica batch and its 20 SIGKILLs take 1.5-2 min each on two loaded cores: 600 s allowed.
function(cell_hil_test name)
  flexcast_gtest(${name} SOURCES ${name}.cpp LIBS flexcast_cell TIMING_LOCK TIMEOUT 600
                 DEPENDS cellsim)
endfunction()

cell_test(cell_config_test)
cell_test(cell_packml_test)
cell_test(cell_schedule_test)
cell_test(cell_journal_test)
cell_test(cell_clock_test)
cell_test(cell_sim_launcher_test)
cell_test(celld_cli_test)
add_dependencies(celld_cli_test celld)

cell_hil_test(cell_batch_hil_test)
cell_hil_test(cell_faults_hil_test)
cell_hil_test(cell_schedule_hil_test)
cell_hil_test(cell_crash_hil_test)
cell_hil_test(cell_clock_hil_test)
target_link_libraries(cell_crash_hil_test PRIVATE flexcast_cellctl)
add_dependencies(cell_crash_hil_test celld)

foreach(folder api cellctl)
  add_subdirectory(${folder})
endforeach()
