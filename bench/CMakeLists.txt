# bench/: benchmarks and their scripts; built with the project, never run by ctest.
foreach(folder planner firmware_protocols drivers sim cell)
  add_subdirectory(${folder})
endforeach()
