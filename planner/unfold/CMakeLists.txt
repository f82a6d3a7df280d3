# The Unfolder (seed 2.2.1–2.2.2): candidate cuts of a patch layout and the simulation-driven
# greedy removal of cuts; tool command `flexmold unfold`.
add_library(flexcast_unfold STATIC cut_graph.cpp unfolder.cpp simulation_proxy.cpp simulation_resolution.cpp
    history_plot.cpp feasibility_gate.cpp layout_verification.cpp
    unfold_command.cpp)
target_link_libraries(flexcast_unfold
    PUBLIC flexcast_simulation flexcast_planner flexcast_layout
    PRIVATE flexcast_render TBB::tbb nlohmann_json::nlohmann_json)
set_property(GLOBAL APPEND PROPERTY FLEXMOLD_STAGE_LIBRARIES flexcast_unfold)
