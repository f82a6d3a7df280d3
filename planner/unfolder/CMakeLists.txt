# The Unfolder (seed 2.2.1–2.2.2): candidate cuts of a patch layout and the simulation-driven
# greedy removal of cuts; tool command `flexmold unfold`.
add_library(flexcast_unfolder STATIC cut_graph.cpp unfolder.cpp simulation_proxy.cpp simulation_resolution.cpp
    history_plot.cpp feasibility_gate.cpp layout_verification.cpp retry_policy.cpp cut_smoothing.cpp
    unfold_command.cpp)
target_link_libraries(flexcast_unfolder
    PUBLIC flexcast_extraction flexcast_planner flexcast_patchgen
    PRIVATE flexcast_render flexcast_repair TBB::tbb nlohmann_json::nlohmann_json)
