# Planner benchmarks, one folder per stage; scripts-only folders (repair, unfolder) have no CMake.
foreach(stage check extraction moldgen patchgen shapes supportgen)
  add_subdirectory(${stage})
endforeach()
