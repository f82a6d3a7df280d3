flexcast_gtest(planner_recipe_tests
  SOURCES casting_recipe_test.cpp
  LIBS flexcast_recipe flexcast_moldgen flexcast_planner nlohmann_json::nlohmann_json)
add_dependencies(planner_recipe_tests flexmold)
