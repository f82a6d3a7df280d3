# PatchGen: initial patch layout (VSA / geodesic Voronoi), disk clean-up, merging, boundaries,
# removability check through the extraction simulation, PLY output and `flexmold patchgen`.
add_library(flexcast_patchgen STATIC
    face_graph.cpp
    surface_partition.cpp
    patch_topology.cpp
    patch_boundaries.cpp
    patchgen.cpp
    patch_ply.cpp
    patchgen_command.cpp)
target_link_libraries(flexcast_patchgen PUBLIC flexcast_planner flexcast_extraction PRIVATE flexcast_render TBB::tbb nlohmann_json::nlohmann_json)
