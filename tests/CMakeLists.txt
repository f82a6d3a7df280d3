# tests/ mirrors the sources; each folder's CMakeLists adds its GoogleTest executables to ctest.

# The machine has two cores. Tests that wait on wall-clock time (hardware-in-the-loop tests
# against cellsim, cellio, the Python peers, driver tests over ptys) and tests that keep both
# cores busy (the fuzz smoke run, the plan tests) all hold this one ctest resource lock, so a
# timing test never shares the cores with a heavy one, and two simulated cells never overlap.
# tests/cell uses the same name.
set(FLEXCAST_TIMING_LOCK cell_hil)

# flexcast_gtest(NAME SOURCES a.cpp ... LIBS lib ... [TIMING_LOCK] [PREFIX P] [TIMEOUT S]
#                [DEPENDS target ...]): a GoogleTest executable whose tests ctest discovers one by
# one, each named P<Suite.Test> and allowed S seconds (900 when not given); TIMING_LOCK makes each
# of them hold FLEXCAST_TIMING_LOCK; DEPENDS builds the binaries they run (cellsim, celld...)
# first. Tests find the repository and the build through two definitions.
function(flexcast_gtest name)
  cmake_parse_arguments(T "TIMING_LOCK" "PREFIX;TIMEOUT" "SOURCES;LIBS;DEPENDS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main GTest::gmock)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE FLEXCAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             FLEXCAST_BUILD_DIR="${PROJECT_BINARY_DIR}")
  if(T_DEPENDS)
    add_dependencies(${name} ${T_DEPENDS})
  endif()
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 900)
  endif()
  set(discovery DISCOVERY_TIMEOUT 60)
  if(T_PREFIX)
    list(APPEND discovery TEST_PREFIX ${T_PREFIX})
  endif()
  set(lock)
  if(T_TIMING_LOCK)
    set(lock RESOURCE_LOCK ${FLEXCAST_TIMING_LOCK})
  endif()
  gtest_discover_tests(${name} ${discovery} PROPERTIES TIMEOUT ${T_TIMEOUT} ${lock})
endfunction()

add_subdirectory(planner)
add_subdirectory(firmware_protocols)
add_subdirectory(drivers)
add_subdirectory(sim)
add_subdirectory(cell)
add_subdirectory(tools)
