# Report tests (suites named Report*): the parts in GoogleTest, the whole page in headless
# Chromium (Selenium). The browser test plans a 60 mm ball and runs Chromium on both cores, so
# it holds the timing lock (tests/CMakeLists.txt).
flexcast_gtest(report_tests
  SOURCES
    ../helpers/test_meshes.cpp
    report_parts_test.cpp
    print_facts_test.cpp
  LIBS flexcast_report flexcast_render nlohmann_json::nlohmann_json)

find_program(FLEXCAST_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
add_test(NAME ReportBrowser.report_in_chromium
         COMMAND ${FLEXCAST_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/report_browser_test.py
                 $<TARGET_FILE:flexmold>)
set_tests_properties(ReportBrowser.report_in_chromium PROPERTIES TIMEOUT 900 RESOURCE_LOCK ${FLEXCAST_TIMING_LOCK})
