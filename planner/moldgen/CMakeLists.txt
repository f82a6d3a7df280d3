# MoldGen: shell, cuts, pegs, orientation, pour hole and vents. OpenVDB stays inside
# distance_field.cpp (it compiles slowly and is the one adapter owning its types).
add_library(flexcast_moldgen STATIC
    distance_field.cpp
    vent_planner.cpp
    mold_geometry.cpp
    cut_sheet.cpp
    mold_check.cpp
    lean_mesh.cpp
    mold_generator.cpp
    mold_summary.cpp
    moldgen_command.cpp)
target_include_directories(flexcast_moldgen PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flexcast_moldgen
    PUBLIC flexcast_planner
    PRIVATE OpenVDB::openvdb OpenMeshCore OpenMeshTools TBB::tbb nlohmann_json::nlohmann_json)
