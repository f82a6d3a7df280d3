# The plan tests run the whole pipeline on both cores: they hold the timing lock
# (tests/CMakeLists.txt) so no wall-clock test runs beside them.
flexcast_gtest(plan_tests SOURCES ../helpers/test_meshes.cpp ../helpers/tool_runner.cpp plan_command_test.cpp
               plan_moldgen_options_test.cpp plan_library_test.cpp LIBS flexcast_pipeline flexcast_planner
               TIMING_LOCK)
add_dependencies(plan_tests flexmold)
flexcast_gtest(plan_resume_tests SOURCES ../helpers/test_meshes.cpp ../helpers/tool_runner.cpp plan_resume_test.cpp
               LIBS flexcast_planner TIMING_LOCK)
add_dependencies(plan_resume_tests flexmold)
