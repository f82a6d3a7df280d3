# report.html's parts: SVG plots and colour bars, numbered cut pictures and the cut table, the
# extraction sequence, the offline 3D view (three.js from Debian), the casting sheet and its PDF.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/viewer.js)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/viewer.js FLEXCAST_VIEWER_JS)
configure_file(viewer_js.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/viewer_js.cpp @ONLY)
add_library(flexcast_report STATIC
    svg_plot.cpp cut_table.cpp cut_views.cpp extraction_frames.cpp viewer_mesh.cpp viewer_scene.cpp
    casting_sheet.cpp pdf_export.cpp print_facts.cpp ${CMAKE_CURRENT_BINARY_DIR}/viewer_js.cpp)
target_link_libraries(flexcast_report
    PUBLIC flexcast_planner flexcast_render Eigen3::Eigen nlohmann_json::nlohmann_json
    PRIVATE flexcast_extraction flexcast_unfolder TBB::tbb)
