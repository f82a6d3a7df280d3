// The API's routes without sockets: every bad request gets its status, names its field, and
// leaves the cell as it was; good requests reach the cell.
#include "cell/api/api_routes.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "tests/cell/api/job_folder.h"
#include "tests/cell/api/mini_cell.h"

namespace flexcast::cell {
namespace {

using nlohmann::json;
using testing::JobFolder;
using testing::MiniCell;

std::string batch_body(const std::string& dir, int replicas = 10, int molds = 2) {
  return json{{"job_dir", dir}, {"replicas", replicas}, {"molds", molds}}.dump();
}

/// Routes a request and checks it was refused with `status`, naming `field`, changing nothing.
void expect_refused(MiniCell& cell, const char* method, const char* target, const std::string& body,
                    int status, const std::string& field) {
  const json before = cell.status();
  const int changes = cell.changes();
  const ApiReply reply = route_api_request(cell, method, target, body);
  EXPECT_EQ(reply.http_status, status)
      << method << " " << target << " " << body << ": " << reply.body;
  const json doc = json::parse(reply.body);
  EXPECT_EQ(doc.value("status", 0), status);
  EXPECT_FALSE(doc.value("error", "").empty());
  if (field.empty())
    EXPECT_FALSE(doc.contains("field")) << reply.body;
  else
    EXPECT_EQ(doc.value("field", ""), field) << reply.body;
  EXPECT_EQ(cell.status(), before);
  EXPECT_EQ(cell.changes(), changes);
}

TEST(CellApiRoutes, MalformedAndWrongBatchBodiesNameTheField) {
  MiniCell cell;
  JobFolder job;
  const std::string dir = job.dir.string();
  expect_refused(cell, "POST", "/api/batches", "{\"job_dir\": ", 400, "body");
  expect_refused(cell, "POST", "/api/batches", "[1, 2]", 400, "body");
  expect_refused(cell, "POST", "/api/batches", "", 400, "body");
  expect_refused(cell, "POST", "/api/batches", json{{"replicas", 3}, {"molds", 1}}.dump(), 400,
                 "job_dir");
  expect_refused(cell, "POST", "/api/batches",
                 json{{"job_dir", 7}, {"replicas", 3}, {"molds", 1}}.dump(), 400, "job_dir");
  expect_refused(cell, "POST", "/api/batches", batch_body(dir, 0), 400, "replicas");
  expect_refused(cell, "POST", "/api/batches", batch_body(dir, -5), 400, "replicas");
  expect_refused(cell, "POST", "/api/batches",
                 json{{"job_dir", dir}, {"replicas", 2.5}, {"molds", 1}}.dump(), 400, "replicas");
  expect_refused(cell, "POST", "/api/batches",
                 json{{"job_dir", dir}, {"replicas", "10"}, {"molds", 1}}.dump(), 400, "replicas");
  expect_refused(cell, "POST", "/api/batches", batch_body(dir, 10, 0), 400, "molds");
  expect_refused(cell, "POST", "/api/batches", json{{"job_dir", dir}, {"replicas", 3}}.dump(), 400,
                 "molds");
  // The cell's own refusal (no recipe.json there) keeps its field too.
  expect_refused(cell, "POST", "/api/batches", batch_body("/nonexistent/job"), 400, "job_dir");
}

TEST(CellApiRoutes, UnknownRoutesAndCommandsAre404AndWrongMethods405) {
  MiniCell cell;
  expect_refused(cell, "GET", "/api/nothing", "", 404, "");
  expect_refused(cell, "GET", "/", "", 404, "");
  expect_refused(cell, "POST", "/api/commands/launch", "", 404, "");
  expect_refused(cell, "POST", "/api/commands/", "", 404, "");
  expect_refused(cell, "POST", "/api/commands/start/now", "", 404, "");
  expect_refused(cell, "GET", "/api/statusx", "", 404, "");
  const ApiReply wrong_method = route_api_request(cell, "POST", "/api/status", "");
  EXPECT_EQ(wrong_method.http_status, 405);
  EXPECT_EQ(wrong_method.allow, "GET");
  EXPECT_EQ(route_api_request(cell, "DELETE", "/api/batches", "").http_status, 405);
}

TEST(CellApiRoutes, CommandsNotAllowedNowAre409) {
  MiniCell cell;
  JobFolder job;
  for (const char* command : {"start", "hold", "unhold", "stop", "reset", "abort"})
    expect_refused(cell, "POST", (std::string("/api/commands/") + command).c_str(), "", 409, "");
  ASSERT_EQ(
      route_api_request(cell, "POST", "/api/batches", batch_body(job.dir.string())).http_status,
      201);
  expect_refused(cell, "POST", "/api/commands/hold", "", 409, "");
  ASSERT_EQ(route_api_request(cell, "POST", "/api/commands/start", "").http_status, 200);
  expect_refused(cell, "POST", "/api/commands/start", "", 409, "");
  expect_refused(cell, "POST", "/api/commands/reset", "", 409, "");
  expect_refused(cell, "POST", "/api/batches", batch_body(job.dir.string()), 409, "");
  EXPECT_EQ(cell.status()["state"], "Execute");
}

TEST(CellApiRoutes, PromptAnswersAreCheckedBeforeTheCellSeesThem) {
  MiniCell cell;
  JobFolder job;
  ASSERT_EQ(route_api_request(cell, "POST", "/api/batches", batch_body(job.dir.string(), 1, 1))
                .http_status,
            201);
  ASSERT_EQ(route_api_request(cell, "POST", "/api/commands/start", "").http_status, 200);
  const std::string id = cell.prompts().at(0).at("id");
  const std::string target = "/api/prompts/" + id;
  expect_refused(cell, "POST", target.c_str(), "", 400, "body");
  expect_refused(cell, "POST", target.c_str(), "{}", 400, "answer");
  expect_refused(cell, "POST", target.c_str(), R"({"answer": "maybe"})", 400, "answer");
  expect_refused(cell, "POST", target.c_str(), R"({"answer": 1})", 400, "answer");
  expect_refused(cell, "POST", target.c_str(), R"({"answer": "good"})", 400,
                 "answer");  // a prepare prompt
  expect_refused(cell, "POST", "/api/prompts/p99", R"({"answer": "confirm"})", 404, "");
  expect_refused(cell, "POST", "/api/prompts/..%2F", R"({"answer": "confirm"})", 400, "id");
  // Held: answering is not allowed now.
  ASSERT_EQ(route_api_request(cell, "POST", "/api/commands/hold", "").http_status, 200);
  expect_refused(cell, "POST", target.c_str(), R"({"answer": "confirm"})", 409, "");
}

TEST(CellApiRoutes, ABatchRunsToCompleteThroughTheRoutes) {
  MiniCell cell;
  JobFolder job;
  const ApiReply submitted =
      route_api_request(cell, "POST", "/api/batches", batch_body(job.dir.string(), 3, 2));
  ASSERT_EQ(submitted.http_status, 201) << submitted.body;
  EXPECT_EQ(json::parse(submitted.body)["batch"]["target"], 3);
  ASSERT_EQ(route_api_request(cell, "POST", "/api/commands/start?x=1", "").http_status, 200);
  for (int answered = 0; answered < 20 && cell.status()["state"] == "Execute"; ++answered) {
    const json prompt = json::parse(route_api_request(cell, "GET", "/api/prompts", "").body).at(0);
    const std::string answer = prompt["buttons"][0];
    const ApiReply r =
        route_api_request(cell, "POST", "/api/prompts/" + prompt["id"].get<std::string>(),
                          json{{"answer", answer}}.dump());
    ASSERT_EQ(r.http_status, 200) << r.body;
  }
  const json status = json::parse(route_api_request(cell, "GET", "/api/status", "").body);
  EXPECT_EQ(status["state"], "Complete");
  EXPECT_EQ(status["batch"]["good"], 3);
  EXPECT_EQ(status["batch"]["shots"], 4);  // two molds a cycle: the second cycle pours two
  const ApiReply metrics = route_api_request(cell, "GET", "/metrics", "", "flexcast_api_x 1\n");
  EXPECT_EQ(metrics.content_type.rfind("text/plain", 0), 0u);
  EXPECT_NE(metrics.body.find("flexcast_batch_good 3\n"), std::string::npos);
  EXPECT_NE(metrics.body.find("flexcast_api_x 1"), std::string::npos);
}

TEST(CellApiRoutes, OpenApiDocumentsEveryRouteAndCommand) {
  std::ifstream in(FLEXCAST_SOURCE_DIR "/cell/api/openapi.yaml");
  const std::string doc((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_FALSE(doc.empty());
  for (const auto& [method, path] : api_route_list()) {
    const auto at = doc.find("\n  " + path + ":\n");
    ASSERT_NE(at, std::string::npos) << path << " is not in openapi.yaml";
    const auto next = doc.find("\n  /", at + 1);
    std::string verb = method;
    for (char& c : verb) c = static_cast<char>(std::tolower(c));
    const auto operation = doc.find("\n    " + verb + ":\n", at);
    EXPECT_TRUE(operation != std::string::npos && operation < next) << method << " " << path;
  }
  std::string commands;
  for (const std::string& name : api_command_names())
    commands += (commands.empty() ? "" : ", ") + name;
  EXPECT_NE(doc.find("enum: [" + commands + "]"), std::string::npos) << commands;
}

}  // namespace
}  // namespace flexcast::cell
