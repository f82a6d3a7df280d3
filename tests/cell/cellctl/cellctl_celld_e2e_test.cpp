// End to end: the real `celld --sim` (which starts cellsim) driven only by the cellctl binary,
// as an operator would: submit, dry-run, start, wait, status. The auto-operator answers the
// prompts; the batch must end Complete with the target of good replicas, and the dry run's
// plan of the same batch must be in step with what the cell really took.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <thread>

#include "helpers/cell_fixture.h"

namespace flexcast::cell {
namespace {

using nlohmann::json;

std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

/// A celld child process; its stdout (one JSON line per event) goes to `log`.
class Celld {
 public:
  Celld(const std::vector<std::string>& args, std::filesystem::path log) : log_(std::move(log)) {
    std::vector<std::string> argv_text = {FLEXCAST_BUILD_DIR "/cell/celld"};
    argv_text.insert(argv_text.end(), args.begin(), args.end());
    pid_ = ::fork();
    if (pid_ == 0) {
      std::vector<char*> argv;
      for (std::string& a : argv_text) argv.push_back(a.data());
      argv.push_back(nullptr);
      if (!std::freopen(log_.c_str(), "w", stdout)) _exit(126);
      ::dup2(::fileno(stdout), ::fileno(stderr));
      ::execv(argv[0], argv.data());
      _exit(127);
    }
  }
  ~Celld() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGTERM);
    int status = 0;
    ::waitpid(pid_, &status, 0);
  }
  /// The API port celld reports on its first line (0 if it exits or says nothing in time).
  int wait_for_port(std::chrono::seconds limit) {
    const auto deadline = std::chrono::steady_clock::now() + limit;
    while (std::chrono::steady_clock::now() < deadline) {
      std::istringstream lines(slurp(log_));
      for (std::string line; std::getline(lines, line);) {
        const json j = json::parse(line, nullptr, false);
        if (j.is_object() && j.value("type", "") == "celld") return j.value("port", 0);
      }
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return 0;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return 0;
  }
  std::string log() const { return slurp(log_); }

 private:
  std::filesystem::path log_;
  pid_t pid_ = -1;
};

struct Output {
  int exit_code = -1;
  std::string out, err;
};

Output cellctl(const std::filesystem::path& scratch, const std::string& args) {
  const std::string command = FLEXCAST_BUILD_DIR "/cell/cellctl/cellctl " + args + " >" +
                              (scratch / "out").string() + " 2>" + (scratch / "err").string();
  const int status = std::system(command.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(scratch / "out"), slurp(scratch / "err")};
}

TEST(CellctlCelldE2e, AnOperatorRunsABatchOnTheSimulatedCellWithCellctlOnly) {
  testing::TempDir dir;
  const auto job = dir.path / "job";
  const std::filesystem::path sample = FLEXCAST_SOURCE_DIR "/tests/cell/data/sample_job";
  if (std::filesystem::exists(sample / "recipe.json")) std::filesystem::copy(sample, job);
  else testing::write_job(job);
  const auto state = dir.path / "state";
  Celld celld({"--sim", "--state-dir", state.string(), "--time-scale", "300", "--auto-operator",
               "20,0.25", "--listen", "127.0.0.1:0"},
              dir.path / "celld.log");
  const int port = celld.wait_for_port(std::chrono::seconds(20));
  ASSERT_GT(port, 0) << celld.log();
  const std::string base = "--url http://127.0.0.1:" + std::to_string(port) + " --state-dir " + state.string() + " ";

  const Output plan = cellctl(dir.path, "dry-run " + job.string() +
                                            " --replicas 6 --molds 4 --faulty 0.25 --auto-operator 20 --json");
  ASSERT_EQ(plan.exit_code, 0) << plan.err;
  const json planned = json::parse(plan.out);
  EXPECT_EQ(planned["replicas"]["good"], 6);

 Output r = cellctl(dir.path, base + "wait --ready --timeout 60 --poll 0.1");
  ASSERT_EQ(r.exit_code, 0) << r.err << celld.log();
  r = cellctl(dir.path, base + "submit " + job.string() + " --replicas 6 --molds 4");
  ASSERT_EQ(r.exit_code, 0) << r.err << celld.log();
  r = cellctl(dir.path, base + "start");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = cellctl(dir.path, base + "wait --timeout 240");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err << cellctl(dir.path, base + "prompts").out;
  EXPECT_NE(r.out.find("Complete"), std::string::npos) << r.out;

  r = cellctl(dir.path, base + "status --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json status = json::parse(r.out);
  EXPECT_EQ(status["state"], "Complete");
  const json& batch = status["batch"];
  EXPECT_EQ(batch["good"], 6);
  EXPECT_EQ(batch["target"], 6);
  EXPECT_EQ(batch["shots"].get<int>(), batch["good"].get<int>() + batch["faulty"].get<int>());
  EXPECT_EQ(batch["shots"], planned["shots"]);  // the same auto_faulty judgments
  for (const char* key : {"id", "faulty", "molds", "planned_finish_s"}) EXPECT_TRUE(batch.contains(key)) << key;
  r = cellctl(dir.path, base + "devices --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json devices = json::parse(r.out);
  for (const char* device : {"printer", "dispenser", "tilt"}) EXPECT_TRUE(devices.contains(device)) << r.out;
  EXPECT_EQ(cellctl(dir.path, base + "prompts").out, "no open prompts\n");
  r = cellctl(dir.path, base + "start");
  EXPECT_EQ(r.exit_code, 4);  // Complete: start is not allowed (409)
  EXPECT_NE(r.err.find("409"), std::string::npos) << r.err;

  if (batch.contains("started_s") && batch.contains("finished_s")) {
    const double took_s = batch["finished_s"].get<double>() - batch["started_s"].get<double>();
    const double plan_s = planned["makespan_s"].get<double>();
    RecordProperty("cell_makespan_s", std::to_string(took_s));
    RecordProperty("dry_run_makespan_s", std::to_string(plan_s));
    EXPECT_GT(took_s, 0.5 * plan_s);
    EXPECT_LT(took_s, 2.0 * plan_s);
    std::cout << "cell took " << took_s << " s, dry run planned " << plan_s << " s (lower bound "
              << planned["lower_bound_s"] << " s)\n";
  }
}

}  // namespace
}  // namespace flexcast::cell
