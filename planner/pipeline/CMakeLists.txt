# `flexmold plan`: every stage in one resumable command, and report.html.
add_library(flexcast_pipeline STATIC plan_stages.cpp plan_preflight.cpp plan_summary.cpp plan_report.cpp plan_command.cpp)
target_link_libraries(flexcast_pipeline
    PUBLIC flexcast_planner
    PRIVATE flexcast_patchgen flexcast_unfolder flexcast_moldgen flexcast_supportgen flexcast_recipe flexcast_render flexcast_report flexcast_repair
            nlohmann_json::nlohmann_json)
