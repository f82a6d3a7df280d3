#pragma once
// The API's routes as a pure function: method, target and body in, status and document out. The
// HTTP server (http_server.h) calls it after the bearer token has been checked; nothing here
// touches a socket, so every route and every bad request is testable on its own.
//
//   GET  /api/status | /api/devices | /api/prompts ─► CellApi::status()/devices()/prompts()
//   POST /api/batches {"job_dir","replicas","molds"} ─► shape checked ─► CellApi::submit()
//   POST /api/commands/NAME                         ─► name checked  ─► CellApi::command()
//   POST /api/prompts/ID {"answer"}                 ─► answer checked ─► CellApi::confirm()
//   GET  /metrics                                   ─► CellApi::metrics() + the server's own
//   anything else: 404 (405 for a known path with another method)

#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "cell/api/cell_api.h"

namespace flexcast::cell {

/// One reply of the API.
struct ApiReply {
  int http_status = 200;                          ///< HTTP status code
  std::string content_type = "application/json";  ///< media type of `body`
  std::string body;                               ///< the document
  std::string allow;                              ///< with 405: the methods the path accepts
};

/// The commands POST /api/commands/NAME accepts, in PackML order.
const std::vector<std::string>& api_command_names();

/// Every route as (method, path) with openapi.yaml's parameter names ("/api/prompts/{id}").
std::vector<std::pair<std::string, std::string>> api_route_list();

/// A 4xx/5xx reply: {"status", "error", "field"} (`field` only when given).
ApiReply api_error_reply(int http_status, std::string error, std::string field = {});

/// Serves one authorised request; `server_metrics` is appended to GET /metrics.
ApiReply route_api_request(CellApi& api, std::string_view method, std::string_view target,
                           std::string_view body, std::string_view server_metrics = {});

}  // namespace flexcast::cell
