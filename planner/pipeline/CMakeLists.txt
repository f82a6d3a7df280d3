# `plan`: every stage in one resumable library call (plan.h), report.html, and the command
# `flexmold plan` over it.
add_library(flexcast_pipeline STATIC plan.cpp plan_stages.cpp plan_preflight.cpp plan_summary.cpp plan_report.cpp plan_command.cpp)
target_link_libraries(flexcast_pipeline
    PUBLIC flexcast_planner flexcast_patchgen flexcast_unfolder flexcast_moldgen flexcast_supportgen flexcast_recipe flexcast_repair
    PRIVATE flexcast_render flexcast_report
            nlohmann_json::nlohmann_json)
