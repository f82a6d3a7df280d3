// The cellctl binary against a real API server (over a MiniCell): every verb's round trip, the
// exit codes of each failure, and wait's state codes.
#include <gtest/gtest.h>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/cell/api/api_test_server.h"
#include "tests/cell/cellctl/cellctl_runner.h"

namespace flexcast::cell {
namespace {

using nlohmann::json;
using testing::ApiTestServer;
using testing::CellctlRun;

/// A scratch folder with a token file and a job folder, and a way to run cellctl against `port`.
class Cellctl {
 public:
  explicit Cellctl(unsigned short port) : port_(port) {
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(job_dir());
    std::ofstream(job_dir() / "recipe.json") << "{}";
    std::ofstream(token_file()) << testing::kTestToken << "\n";
  }
  ~Cellctl() { std::filesystem::remove_all(dir_); }
  std::filesystem::path job_dir() const { return dir_ / "job"; }
  std::filesystem::path token_file() const { return dir_ / "token"; }
  /// Runs `cellctl --url ... --token-file ... ARGS` (or `raw` arguments only).
  CellctlRun operator()(const std::string& args, bool raw = false,
                        const std::string& env = "") const {
    const std::string base = raw ? ""
                                 : "--url http://127.0.0.1:" + std::to_string(port_) +
                                       " --token-file " + token_file().string() + " ";
    return testing::run_cellctl(dir_, base + args, env);
  }

 private:
  unsigned short port_;
  std::filesystem::path dir_ = std::filesystem::temp_directory_path() /
                               ("cellctl_test_" + std::to_string(::getpid()) + "_" +
                                ::testing::UnitTest::GetInstance()->current_test_info()->name());
};

/// The id of the first open prompt.
std::string first_prompt(ApiTestServer& server) {
  return server.on_cell([&] { return server.cell().prompts().at(0).at("id").get<std::string>(); });
}

TEST(CellctlVerbs, ABatchRoundTripsFromSubmitToComplete) {
  ApiTestServer server;
  Cellctl cellctl(server.port());
  CellctlRun r = cellctl("submit " + cellctl.job_dir().string() + " --replicas 2 --molds 1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("submitted batch 1"), std::string::npos) << r.out;
  r = cellctl("status --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json status = json::parse(r.out);
  EXPECT_EQ(status["state"], "Idle");
  for (const char* key : {"id", "target", "good", "faulty", "shots", "molds", "planned_finish_s"})
    EXPECT_TRUE(status["batch"].contains(key)) << key;
  EXPECT_EQ(status["batch"]["target"], 2);
  r = cellctl("start");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "start: state Execute\n");
  r = cellctl("prompts");
  EXPECT_NE(r.out.find("p1 "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("confirm"), std::string::npos) << r.out;
  ASSERT_EQ(cellctl("confirm p1").exit_code, 0);
  ASSERT_EQ(cellctl("confirm " + first_prompt(server) + " --faulty").exit_code, 0);
  ASSERT_EQ(cellctl("confirm " + first_prompt(server)).exit_code, 0);  // the next prepare
  ASSERT_EQ(cellctl("confirm " + first_prompt(server) + " --good").exit_code, 0);
  ASSERT_EQ(cellctl("confirm " + first_prompt(server)).exit_code, 0);
  r = cellctl("confirm " + first_prompt(server) + " --good");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("answered good: state Complete"), std::string::npos) << r.out;
  r = cellctl("status");
  EXPECT_NE(r.out.find("state            Complete"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("good             2 of 2"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("faulty           1"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("shots            3"), std::string::npos) << r.out;
  r = cellctl("wait --timeout 5");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  r = cellctl("devices");
  EXPECT_NE(r.out.find("dispenser  link=up shots=3 state=idle"), std::string::npos) << r.out;
  EXPECT_EQ(json::parse(cellctl("devices --json").out)["dispenser"]["shots"], 3);
  EXPECT_EQ(cellctl("reset").exit_code, 0);
  EXPECT_EQ(json::parse(cellctl("status --json").out)["batch"], nullptr);
}

TEST(CellctlVerbs, RefusalsCarryTheServersMessageAndExitFour) {
  ApiTestServer server;
  Cellctl cellctl(server.port());
  CellctlRun r = cellctl("hold");
  EXPECT_EQ(r.exit_code, 4);
  EXPECT_EQ(r.err, "cellctl: 409: cannot hold in state Idle\n");
  r = cellctl("submit " + cellctl.job_dir().string() + " --replicas 0 --molds 1");
  EXPECT_EQ(r.exit_code, 4);
  EXPECT_NE(r.err.find("400: replicas must be in [1, 1000000], got 0 (field replicas)"),
            std::string::npos)
      << r.err;
  r = cellctl("submit /nonexistent/job --replicas 3 --molds 1");
  EXPECT_EQ(r.exit_code, 4);
  EXPECT_NE(r.err.find("(field job_dir)"), std::string::npos) << r.err;
  r = cellctl("confirm p42");
  EXPECT_EQ(r.exit_code, 4);
  EXPECT_NE(r.err.find("404: no open prompt p42"), std::string::npos) << r.err;
  EXPECT_EQ(server.on_cell([&] { return server.cell().changes(); }), 0);
}

TEST(CellctlVerbs, TokenConnectionAndUsageFailuresHaveTheirOwnCodes) {
  ApiTestServer server;
  Cellctl cellctl(server.port());
  const std::string url = "--url http://127.0.0.1:" + std::to_string(server.port());
  std::ofstream(cellctl.token_file().string() + ".wrong") << "not-the-token\n";
  CellctlRun r =
      cellctl(url + " --token-file " + cellctl.token_file().string() + ".wrong status", true);
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("401"), std::string::npos) << r.err;
  r = cellctl(url + " --state-dir /nonexistent status", true);
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("/nonexistent/token"), std::string::npos) << r.err;
  r = cellctl(url + " --state-dir /nonexistent status", true,
              "FLEXCAST_TOKEN=" + testing::kTestToken);
  EXPECT_EQ(r.exit_code, 0) << r.err;  // the environment's token
  // A port nobody listens on: bind one, note it, close it.
  unsigned short closed_port = 0;
  {
    boost::asio::io_context io;
    boost::asio::ip::tcp::acceptor a(io, {boost::asio::ip::make_address("127.0.0.1"), 0});
    closed_port = a.local_endpoint().port();
  }
  r = cellctl("--url http://127.0.0.1:" + std::to_string(closed_port) + " --token-file " +
                  cellctl.token_file().string() + " status",
              true);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("is celld running?"), std::string::npos) << r.err;
  EXPECT_EQ(cellctl("--url ftp://x status", true).exit_code, 1);
  EXPECT_EQ(cellctl("submit " + cellctl.job_dir().string() + " --replicas 3").exit_code, 1);
  EXPECT_EQ(cellctl("confirm p1 --good --faulty").exit_code, 1);
  EXPECT_EQ(cellctl("launch").exit_code, 1);
  r = cellctl("--help", true);
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("Exit codes:"), std::string::npos);
  EXPECT_NE(r.out.find("http://127.0.0.1:8480"), std::string::npos) << "--url's default";
  for (const char* verb : {"submit", "status", "devices", "prompts", "confirm", "wait", "dry-run"})
    EXPECT_NE(r.out.find(verb), std::string::npos) << "no verb " << verb << " in\n" << r.out;
  r = cellctl("wait --help", true);
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("--timeout"), std::string::npos) << r.out;
  r = cellctl("--request-timeout x status", true);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("--request-timeout"), std::string::npos) << r.err;
}

TEST(CellctlVerbs, WaitExitsWithTheBatchsState) {
  ApiTestServer server;
  Cellctl cellctl(server.port());
  EXPECT_EQ(cellctl("wait --timeout 1").exit_code, 4);          // no batch to wait for
  EXPECT_EQ(cellctl("wait --ready --timeout 1").exit_code, 0);  // but the cell is up
  ASSERT_EQ(cellctl("submit " + cellctl.job_dir().string() + " --replicas 5 --molds 1").exit_code,
            0);
  ASSERT_EQ(cellctl("start").exit_code, 0);
  CellctlRun r = cellctl("wait --timeout 0.3 --poll 0.05");
  EXPECT_EQ(r.exit_code, 13);
  EXPECT_NE(r.err.find("still Execute"), std::string::npos) << r.err;
  ASSERT_EQ(cellctl("hold").exit_code, 0);
  EXPECT_EQ(cellctl("wait").exit_code, 10);
  ASSERT_EQ(cellctl("stop").exit_code, 0);
  EXPECT_EQ(cellctl("wait").exit_code, 12);
  ASSERT_EQ(cellctl("reset").exit_code, 0);
  ASSERT_EQ(cellctl("submit " + cellctl.job_dir().string() + " --replicas 5 --molds 1").exit_code,
            0);
  ASSERT_EQ(cellctl("start").exit_code, 0);
  ASSERT_EQ(cellctl("estop").exit_code, 0);
  r = cellctl("wait");
  EXPECT_EQ(r.exit_code, 11);
  EXPECT_NE(r.out.find("Aborted"), std::string::npos);
}

}  // namespace
}  // namespace flexcast::cell
