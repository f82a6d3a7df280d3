# planner/: mesh intake and checks (and, as later issues land, patch layout, extraction
# simulation, cut optimisation, mold, support, recipe). Tool: flexmold.

# The readers depend on the standard library, Eigen and lib3mf only, so the fuzzer can build them
# with clang on their own (tests/planner/fuzz).
set(FLEXCAST_MESH_READER_SOURCES
    ${CMAKE_CURRENT_SOURCE_DIR}/mesh/indexed_mesh.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/io/mesh_reader.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/io/stl_reader.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/io/obj_reader.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/io/off_reader.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/io/ply_reader.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/io/threemf_reader.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/io/weld.cpp
    CACHE INTERNAL "mesh reader sources (also built by the fuzzer)")

add_library(flexcast_planner STATIC
    ${FLEXCAST_MESH_READER_SOURCES}
    io/mesh_writer.cpp
    io/cut_layout.cpp
    mesh/surface_mesh.cpp
    mesh/labelled_decimation.cpp
    units.cpp
    geometry/exact_predicates.cpp
    geometry/triangle_intersection.cpp
    geometry/aabb_tree.cpp
    check/self_intersection.cpp
    check/mesh_check.cpp
    cli/arguments.cpp
    cli/check_command.cpp)
target_include_directories(flexcast_planner PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(flexcast_planner
    PUBLIC Eigen3::Eigen
    PRIVATE OpenMeshCore OpenMeshTools TBB::tbb lib3mf::lib3mf nlohmann_json::nlohmann_json Boost::headers)

# Stages land as sub-libraries in their own folders; each appends itself to
# FLEXMOLD_STAGE_LIBRARIES so the tool links it.
foreach(stage layout simulation render unfold mold support recipe repair report plan)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${stage}/CMakeLists.txt)
    add_subdirectory(${stage})
  endif()
endforeach()
get_property(flexmold_stage_libraries GLOBAL PROPERTY FLEXMOLD_STAGE_LIBRARIES)

add_executable(flexmold cli/flexmold_main.cpp)
target_link_libraries(flexmold PRIVATE ${flexmold_stage_libraries} flexcast_planner)
