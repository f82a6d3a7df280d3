# API tests: the routes without sockets, the token file, and the Beast server over loopback
# (tests that open sockets or start processes hold the cell_hil resource lock).
add_library(flexcast_test_mini_cell STATIC mini_cell.cpp)
target_include_directories(flexcast_test_mini_cell PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flexcast_test_mini_cell PUBLIC flexcast_cell_api)

flexcast_gtest(cell_api_routes_test SOURCES api_routes_test.cpp LIBS flexcast_test_mini_cell)
flexcast_gtest(cell_api_token_test SOURCES api_token_test.cpp LIBS flexcast_cell_api)
flexcast_gtest(cell_api_http_server_test SOURCES http_server_test.cpp LIBS flexcast_test_mini_cell
               TIMING_LOCK TIMEOUT 120)
