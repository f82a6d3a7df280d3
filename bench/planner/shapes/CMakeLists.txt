# Procedural test shapes (issue 25): the figurine family, a tool that writes them, and the sweep
# that runs the Unfolder over them. The library is shared with tests/planner/shapes.
add_library(flexcast_figurines STATIC figurine.cpp)
target_include_directories(flexcast_figurines PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flexcast_figurines PUBLIC flexcast_planner PRIVATE OpenVDB::openvdb TBB::tbb)

add_executable(make_figurines make_figurines.cpp)
target_link_libraries(make_figurines PRIVATE flexcast_figurines flexcast_render flexcast_planner)

# The extraction search on every patch and two-patch merge of one layout (issue 25).
add_executable(start_probe start_probe.cpp)
target_link_libraries(start_probe PRIVATE flexcast_unfolder flexcast_planner)
