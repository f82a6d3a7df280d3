# Casting recipe: resin library (data/resins) and recipe.json.
add_library(flexcast_recipe STATIC
    resin_library.cpp
    casting_recipe.cpp
    recipe_command.cpp)
target_include_directories(flexcast_recipe PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(flexcast_recipe PRIVATE FLEXCAST_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
target_link_libraries(flexcast_recipe
    PUBLIC flexcast_moldgen flexcast_planner
    PRIVATE nlohmann_json::nlohmann_json)
