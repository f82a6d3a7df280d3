# cell/cellctl: the operator's command line over the cell API, and the batch dry run it shares
# with celld (cell/batch/dry_run.cpp: part of flexcast_cell once that lists it, built here before).
get_target_property(flexcast_cell_sources flexcast_cell SOURCES)
if("batch/dry_run.cpp" IN_LIST flexcast_cell_sources)
  add_library(flexcast_cell_dry_run INTERFACE)
  target_link_libraries(flexcast_cell_dry_run INTERFACE flexcast_cell)
else()
  add_library(flexcast_cell_dry_run STATIC ${PROJECT_SOURCE_DIR}/cell/batch/dry_run.cpp)
  target_link_libraries(flexcast_cell_dry_run PUBLIC flexcast_cell)
endif()

add_library(flexcast_cellctl STATIC api_client.cpp cellctl_format.cpp cellctl_verbs.cpp cellctl_dry_run.cpp)
target_include_directories(flexcast_cellctl PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flexcast_cellctl PUBLIC flexcast_cell_api flexcast_cell_dry_run Boost::headers
                      nlohmann_json::nlohmann_json)

add_executable(cellctl cellctl_main.cpp)
target_link_libraries(cellctl PRIVATE flexcast_cellctl)
