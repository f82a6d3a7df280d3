# `flexmold plan`: every stage in one resumable command, and report.html.
add_library(flexcast_plan STATIC plan_stages.cpp plan_preflight.cpp plan_summary.cpp plan_report.cpp plan_command.cpp)
target_link_libraries(flexcast_plan
    PUBLIC flexcast_planner
    PRIVATE flexcast_layout flexcast_unfold flexcast_mold flexcast_support flexcast_recipe flexcast_render flexcast_report flexcast_repair
            nlohmann_json::nlohmann_json)
set_property(GLOBAL APPEND PROPERTY FLEXMOLD_STAGE_LIBRARIES flexcast_plan)
