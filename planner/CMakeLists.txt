# planner/: the FlexMold planner. This folder's library is the mesh intake (readers, writers,
# checks, geometry); each stage is a library in its own folder. Tool: flexmold.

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
    io/atomic_file.cpp
    mesh/surface_mesh.cpp
    mesh/labelled_decimation.cpp
    mesh/disjoint_sets.cpp
    mesh/mesh_components.cpp
    units.cpp
    geometry/exact_predicates.cpp
    geometry/triangle_intersection.cpp
    geometry/aabb_tree.cpp
    check/self_intersection.cpp
    check/mesh_check.cpp
    cli/command_line.cpp
    cli/option_flags.cpp
    cli/check_command.cpp)
target_include_directories(flexcast_planner PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flexcast_planner
    PUBLIC Eigen3::Eigen
    PRIVATE OpenMeshCore OpenMeshTools TBB::tbb lib3mf::lib3mf nlohmann_json::nlohmann_json Boost::headers)

# One library per stage, in the folder named after its command.
foreach(stage render extraction patchgen unfolder moldgen supportgen recipe repair report pipeline)
  add_subdirectory(${stage})
endforeach()

add_executable(flexmold cli/flexmold_main.cpp)
target_link_libraries(flexmold PRIVATE flexcast_pipeline flexcast_patchgen flexcast_unfolder flexcast_moldgen
                                       flexcast_supportgen flexcast_recipe flexcast_repair flexcast_report
                                       flexcast_planner)
