// End to end: the real `celld --sim` (which starts cellsim) driven only by the cellctl binary,
// as an operator would: submit, dry-run, start, wait, status. The auto-operator answers the
// prompts; the batch must end Complete with the target of good replicas, and the dry run's
// plan of the same batch must be in step with what the cell really took.
#include <gtest/gtest.h>

#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <sstream>

#include "tests/cell/cellctl/cellctl_runner.h"
#include "tests/cell/helpers/cell_fixture.h"
#include "tests/cell/helpers/celld_process.h"

namespace flexcast::cell {
namespace {

using nlohmann::json;

/// The API port on the celld line of a celld log (0 when absent).
int port_in_log(const std::string& log) {
  std::istringstream lines(log);
  for (std::string line; std::getline(lines, line);) {
    const json j = json::parse(line, nullptr, false);
    if (j.is_object() && j.value("type", "") == "celld") return j.value("port", 0);
  }
  return 0;
}

/// A WebSocket on celld's /api/events; `ec` says whether the upgrade was accepted.
struct EventStream {
  boost::asio::io_context io;
  boost::beast::websocket::stream<boost::asio::ip::tcp::socket> ws{io};
  EventStream(int port, const std::string& token, boost::beast::error_code& ec) {
    ws.next_layer().connect(
        {boost::asio::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port)});
    ws.set_option(boost::beast::websocket::stream_base::decorator(
        [token](boost::beast::websocket::request_type& r) {
          if (!token.empty()) r.set(boost::beast::http::field::authorization, "Bearer " + token);
        }));
    ws.handshake("127.0.0.1", "/api/events", ec);
  }
  json read() {
    boost::beast::flat_buffer buffer;
    ws.read(buffer);
    return json::parse(boost::beast::buffers_to_string(buffer.data()));
  }
};

/// The job folder the batch runs: the sample job when the repository has it, else one written.
std::filesystem::path prepare_job(const std::filesystem::path& dir) {
  const auto job = dir / "job";
  const std::filesystem::path sample = FLEXCAST_SOURCE_DIR "/tests/cell/data/sample_job";
  if (std::filesystem::exists(sample / "recipe.json"))
    std::filesystem::copy(sample, job);
  else
    testing::write_job(job);
  return job;
}

/// The batch of `status --json` is the one the dry run planned, Complete with its target.
void expect_complete_as_planned(const json& status, const json& planned) {
  EXPECT_EQ(status["state"], "Complete");
  const json& batch = status["batch"];
  EXPECT_EQ(batch["good"], 6);
  EXPECT_EQ(batch["target"], 6);
  EXPECT_EQ(batch["shots"].get<int>(), batch["good"].get<int>() + batch["faulty"].get<int>());
  EXPECT_EQ(batch["shots"], planned["shots"]);  // the same auto_faulty judgments
  for (const char* key : {"id", "faulty", "molds", "planned_finish_s"})
    EXPECT_TRUE(batch.contains(key)) << key;
}

/// The cell's makespan is within a factor of two of the dry run's.
void expect_makespan_in_step(const json& batch, const json& planned) {
  if (!batch.contains("started_s") || !batch.contains("finished_s")) return;
  const double took_s = batch["finished_s"].get<double>() - batch["started_s"].get<double>();
  const double plan_s = planned["makespan_s"].get<double>();
  ::testing::Test::RecordProperty("cell_makespan_s", std::to_string(took_s));
  ::testing::Test::RecordProperty("dry_run_makespan_s", std::to_string(plan_s));
  EXPECT_GT(took_s, 0.5 * plan_s);
  EXPECT_LT(took_s, 2.0 * plan_s);
  std::cout << "cell took " << took_s << " s, dry run planned " << plan_s << " s (lower bound "
            << planned["lower_bound_s"] << " s)\n";
}

TEST(CellctlCelldE2e, AnOperatorRunsABatchOnTheSimulatedCellWithCellctlOnly) {
  testing::TempDir dir;
  const auto job = prepare_job(dir.path);
  const auto state = dir.path / "state";
  testing::CelldProcess celld;
  ASSERT_TRUE(celld.start({"--sim", "--state-dir", state.string(), "--time-scale", "300",
                           "--auto-operator", "20,0.25", "--listen", "127.0.0.1:0"},
                          dir.path / "celld.log", std::chrono::seconds(20)))
      << celld.log_text();
  const int port = port_in_log(celld.log_text());
  ASSERT_GT(port, 0) << celld.log_text();
  const std::string base =
      "--url http://127.0.0.1:" + std::to_string(port) + " --state-dir " + state.string() + " ";

  const testing::CellctlRun plan = testing::run_cellctl(
      dir.path,
      "dry-run " + job.string() +
          " --replicas 6 --molds 4 --faulty 0.25 --auto-operator 20 --time-scale 300 --json");
  ASSERT_EQ(plan.exit_code, 0) << plan.err;
  const json planned = json::parse(plan.out);
  EXPECT_EQ(planned["replicas"]["good"], 6);

  testing::CellctlRun r =
      testing::run_cellctl(dir.path, base + "wait --ready --timeout 60 --poll 0.1");
  ASSERT_EQ(r.exit_code, 0) << r.err << celld.log_text();
  boost::beast::error_code ec;
  EventStream refused(port, "", ec);
  EXPECT_EQ(ec, boost::beast::websocket::error::upgrade_declined) << ec.message();
  const std::string token = testing::slurp(state / "token").substr(0, 64);
  EventStream events(port, token, ec);
  ASSERT_FALSE(ec) << ec.message();
  EXPECT_EQ(events.read()["type"], "hello");
  r = testing::run_cellctl(dir.path, base + "submit " + job.string() + " --replicas 6 --molds 4");
  ASSERT_EQ(r.exit_code, 0) << r.err << celld.log_text();
  r = testing::run_cellctl(dir.path, base + "start");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = testing::run_cellctl(dir.path, base + "wait --timeout 240");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err
                            << testing::run_cellctl(dir.path, base + "prompts").out;
  EXPECT_NE(r.out.find("Complete"), std::string::npos) << r.out;

  // The stream saw the whole batch, in order: shots, then Complete.
  int shots_seen = 0;
  for (json e = events.read(); !(e["type"] == "state" && e["state"] == "Complete");
       e = events.read())
    if (e["type"] == "shot") ++shots_seen;
  EXPECT_EQ(shots_seen, planned["shots"].get<int>());

  r = testing::run_cellctl(dir.path, base + "status --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json status = json::parse(r.out);
  expect_complete_as_planned(status, planned);
  r = testing::run_cellctl(dir.path, base + "devices --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json devices = json::parse(r.out);
  for (const char* device : {"printer", "dispenser", "tilt"})
    EXPECT_TRUE(devices.contains(device)) << r.out;
  EXPECT_EQ(testing::run_cellctl(dir.path, base + "prompts").out, "no open prompts\n");
  r = testing::run_cellctl(dir.path, base + "start");
  EXPECT_EQ(r.exit_code, 4);  // Complete: start is not allowed (409)
  EXPECT_NE(r.err.find("409"), std::string::npos) << r.err;

  expect_makespan_in_step(status["batch"], planned);
}

}  // namespace
}  // namespace flexcast::cell
