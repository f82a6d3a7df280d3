# cell/: the workcell daemon celld (configuration, journal, batch model and scheduler,
# controller) and its API. See ../shared/DESIGN.md and ../docs/cell.md.
add_library(flexcast_cell STATIC
    config/cell_config.cpp
    journal/sqlite_db.cpp
    journal/journal.cpp
    journal/batch_store.cpp
    batch/packml.cpp
    batch/batch_model.cpp
    batch/job.cpp
    batch/schedule.cpp
    batch/dry_run.cpp
    controller/cell_devices.cpp
    controller/controller.cpp
    controller/controller_flow.cpp
    controller/controller_recovery.cpp
    controller/celld_options.cpp
    controller/sim_launcher.cpp)
target_include_directories(flexcast_cell PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flexcast_cell
    PUBLIC flexcast_drivers Boost::headers nlohmann_json::nlohmann_json SQLite::SQLite3 Threads::Threads)

# The operator API (cell/api) and its client cellctl (cell/cellctl): see cell/api/openapi.yaml.
add_subdirectory(api)

# celld: the workcell daemon (docs/cell.md).
add_executable(celld celld_main.cpp)
target_link_libraries(celld PRIVATE flexcast_cell flexcast_cell_api)
add_subdirectory(cellctl)
