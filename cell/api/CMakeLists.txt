# cell/api: the operator API of celld (Boost.Beast HTTP/1.1 JSON + WebSocket events, bearer
# token) and the token file shared with cellctl. celld builds an ApiServer on its io_context.
add_library(flexcast_cell_api STATIC
    api_token.cpp
    api_routes.cpp
    http_session.cpp
    event_auth.cpp
    event_session.cpp
    http_server.cpp)
target_include_directories(flexcast_cell_api PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flexcast_cell_api PUBLIC Boost::headers nlohmann_json::nlohmann_json Threads::Threads)
