# Pictures: Embree ray-cast renderer of per-face colours (patch layouts, stretch heat maps) to PNG.
add_library(flexcast_render STATIC ray_cast_renderer.cpp)
target_link_libraries(flexcast_render PUBLIC flexcast_planner Eigen3::Eigen PRIVATE embree PNG::PNG TBB::tbb)
