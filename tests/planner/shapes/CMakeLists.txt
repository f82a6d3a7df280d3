# The procedural figurines of bench/planner/shapes (issue 25).
flexcast_gtest(planner_shapes_test SOURCES figurine_test.cpp LIBS flexcast_figurines flexcast_planner)
