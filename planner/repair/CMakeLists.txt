# `flexmold repair`: local fixes and a level-set rebuild that make a mesh pass `flexmold check`.
# The level set goes through the mold stage's DistanceField (the one OpenVDB adapter).
add_library(flexcast_repair STATIC
    face_adjacency.cpp
    mesh_cleanup.cpp
    component_filter.cpp
    hole_filling.cpp
    needle_removal.cpp
    closest_triangle.cpp
    deviation.cpp
    budget_decimation.cpp
    surface_rebuild.cpp
    local_rebuild.cpp
    repair_mesh.cpp
    repair_command.cpp)
target_include_directories(flexcast_repair PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flexcast_repair
    PUBLIC flexcast_planner nlohmann_json::nlohmann_json
    PRIVATE flexcast_moldgen OpenMeshCore OpenMeshTools TBB::tbb)
