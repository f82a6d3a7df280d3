# Planner benchmarks, one folder per stage; scripts-only folders (repair, unfolder) have no CMake.
foreach(stage check extraction moldgen patchgen shapes)
  add_subdirectory(${stage})
endforeach()
