# Planner benchmarks: check here; each stage's benchmarks in the folder of the same name.
foreach(stage check layout simulation render unfold mold support recipe plan shapes)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${stage}/CMakeLists.txt)
    add_subdirectory(${stage})
  endif()
endforeach()
