#include "cell/api/api_routes.h"

#include <algorithm>
#include <cctype>
#include <optional>

namespace flexcast::cell {

namespace {

using nlohmann::json;

/// What a route's handler sees.
struct RouteRequest {
  CellApi& api;
  std::string_view
      rest;  ///< the path after a prefix route's prefix ("start" of /api/commands/start)
  std::string_view body;
  std::string_view server_metrics;
};

/// One route: a method and a path (or a prefix that takes one more segment).
struct Route {
  std::string_view method;
  std::string_view path;
  bool prefix;
  std::string_view parameter;  ///< a prefix route's last segment, as openapi.yaml names it
  ApiReply (*handle)(const RouteRequest&);
};

ApiReply json_reply(const json& document, int http_status = 200) {
  ApiReply reply;
  reply.http_status = http_status;
  reply.body = document.dump();
  return reply;
}

ApiReply outcome_reply(const ApiOutcome& outcome) {
  if (outcome.http_status >= 200 && outcome.http_status < 300)
    return json_reply(outcome.body, outcome.http_status);
  if (outcome.http_status >= 400 && outcome.http_status < 600)
    return api_error_reply(outcome.http_status, outcome.error, outcome.field);
  return api_error_reply(500, "the cell answered with HTTP status " +
                                  std::to_string(outcome.http_status) + " (" + outcome.error + ")");
}

/// Parses a body that must be one JSON object; the error reply otherwise.
std::optional<ApiReply> parse_object(std::string_view body, json& out) {
  try {
    out = json::parse(body);
  } catch (const json::parse_error& e) {
    return api_error_reply(400, std::string("malformed JSON: ") + e.what(), "body");
  }
  if (!out.is_object()) return api_error_reply(400, "the body must be a JSON object", "body");
  return std::nullopt;
}

/// Checks `document[key]` is a whole number in [low, high].
std::optional<ApiReply> check_count(const json& document, const char* key, long low, long high) {
  const auto it = document.find(key);
  if (it == document.end()) return api_error_reply(400, std::string(key) + " is missing", key);
  if (!it->is_number_integer())
    return api_error_reply(400, std::string(key) + " must be a whole number, got " + it->dump(),
                           key);
  const long value = it->get<long>();
  if (value < low || value > high)
    return api_error_reply(400,
                           std::string(key) + " must be in [" + std::to_string(low) + ", " +
                               std::to_string(high) + "], got " + std::to_string(value),
                           key);
  return std::nullopt;
}

ApiReply get_status(const RouteRequest& r) {
  return json_reply(r.api.status());
}
ApiReply get_devices(const RouteRequest& r) {
  return json_reply(r.api.devices());
}
ApiReply get_prompts(const RouteRequest& r) {
  return json_reply(r.api.prompts());
}

ApiReply get_metrics(const RouteRequest& r) {
  ApiReply reply;
  reply.content_type = "text/plain; version=0.0.4; charset=utf-8";
  reply.body = r.api.metrics();
  if (!reply.body.empty() && reply.body.back() != '\n') reply.body += '\n';
  reply.body += r.server_metrics;
  return reply;
}

ApiReply post_batch(const RouteRequest& r) {
  json request;
  if (auto bad = parse_object(r.body, request)) return *bad;
  const auto job = request.find("job_dir");
  if (job == request.end()) return api_error_reply(400, "job_dir is missing", "job_dir");
  if (!job->is_string() || job->get<std::string>().empty())
    return api_error_reply(400, "job_dir must be a non-empty string (the job folder's path)",
                           "job_dir");
  if (auto bad = check_count(request, "replicas", 1, 1000000)) return *bad;
  if (auto bad = check_count(request, "molds", 1, 10000)) return *bad;
  return outcome_reply(r.api.submit(request));
}

ApiReply post_command(const RouteRequest& r) {
  const auto& names = api_command_names();
  if (std::find(names.begin(), names.end(), r.rest) == names.end()) {
    std::string known;
    for (const std::string& n : names) known.append(known.empty() ? "" : ", ").append(n);
    return api_error_reply(404,
                           "unknown command '" + std::string(r.rest) + "' (one of " + known + ")");
  }
  return outcome_reply(r.api.command(std::string(r.rest)));
}

bool valid_prompt_id(std::string_view id) {
  return !id.empty() && id.size() <= 128 && std::all_of(id.begin(), id.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.';
  });
}

ApiReply post_prompt(const RouteRequest& r) {
  if (!valid_prompt_id(r.rest))
    return api_error_reply(400, "a prompt id is letters, digits, '-', '_' or '.'", "id");
  json request;
  if (auto bad = parse_object(r.body, request)) return *bad;
  const auto answer = request.find("answer");
  if (answer == request.end()) return api_error_reply(400, "answer is missing", "answer");
  if (!answer->is_string() || (*answer != "confirm" && *answer != "good" && *answer != "faulty"))
    return api_error_reply(
        400, "answer must be \"confirm\", \"good\" or \"faulty\", got " + answer->dump(), "answer");
  return outcome_reply(r.api.confirm(std::string(r.rest), answer->get<std::string>()));
}

constexpr Route kRoutes[] = {
    {"GET", "/api/status", false, "", get_status},
    {"GET", "/api/devices", false, "", get_devices},
    {"GET", "/api/prompts", false, "", get_prompts},
    {"GET", "/metrics", false, "", get_metrics},
    {"POST", "/api/batches", false, "", post_batch},
    {"POST", "/api/commands/", true, "{name}", post_command},
    {"POST", "/api/prompts/", true, "{id}", post_prompt},
};

/// Whether `path` is the route's path, with `rest` the segment after a prefix route's prefix.
bool matches(const Route& route, std::string_view path, std::string_view& rest) {
  if (!route.prefix) return path == route.path;
  if (path.size() <= route.path.size() || path.substr(0, route.path.size()) != route.path)
    return false;
  rest = path.substr(route.path.size());
  return rest.find('/') == std::string_view::npos;
}

}  // namespace

const std::vector<std::string>& api_command_names() {
  static const std::vector<std::string> names = {"start", "hold",  "unhold", "suspend",
                                                 "stop",  "abort", "reset",  "estop"};
  return names;
}

std::vector<std::pair<std::string, std::string>> api_route_list() {
  std::vector<std::pair<std::string, std::string>> routes;
  for (const Route& r : kRoutes)
    routes.emplace_back(std::string(r.method), std::string(r.path) + std::string(r.parameter));
  routes.emplace_back("GET", "/api/events");  // the WebSocket, served by the HTTP session
  return routes;
}

ApiReply api_error_reply(int http_status, std::string error, std::string field) {
  json document = {{"status", http_status}, {"error", std::move(error)}};
  if (!field.empty()) document["field"] = std::move(field);
  return json_reply(document, http_status);
}

ApiReply route_api_request(CellApi& api, std::string_view method, std::string_view target,
                           std::string_view body, std::string_view server_metrics) {
  const std::string_view path = target.substr(0, target.find('?'));
  std::string allow;
  for (const Route& route : kRoutes) {
    std::string_view rest;
    if (!matches(route, path, rest)) continue;
    if (route.method == method) return route.handle(RouteRequest{api, rest, body, server_metrics});
    allow.append(allow.empty() ? "" : ", ").append(route.method);
  }
  if (allow.empty()) return api_error_reply(404, "no route " + std::string(path));
  ApiReply reply = api_error_reply(405, std::string(method) + " is not allowed on " +
                                            std::string(path) + " (use " + allow + ")");
  reply.allow = allow;
  return reply;
}

}  // namespace flexcast::cell
