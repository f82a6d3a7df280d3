// celld SIGKILLed at 20 random moments of the 200-replica batch (the repository's sample
// job, the drivers' fault mix), restarted on the same journal and devices each time: it comes
// back Held (never resumed on its own), and after unhold the batch ends with the same totals:
// exactly the target of good replicas, no shot id twice, every shot in the journal.
#include <gtest/gtest.h>

#include <random>

#include "tests/cell/helpers/cell_fixture.h"
#include "tests/cell/helpers/celld_process.h"
#include "tests/cell/helpers/journal_check.h"

namespace flexcast::cell {
namespace {

using namespace std::chrono_literals;

TEST(CellCrashHil, KilledAtRandomMomentsComesBackHeldAndLosesNothing) {
  testing::TempDir dir;
  drivers::testing::CellsimProcess sim;
  ASSERT_TRUE(sim.start({"--time-scale", "300", "--seed", "9", "--faults",
                         "printer.corrupt=0.02,printer.drop_ok=0.01,dispenser.drop_response=0.05,"
                         "tilt.drop_response=0.03"}))
      << sim.stderr_text();
  const std::filesystem::path state = dir.path / "state";
  const std::vector<std::string> args = {
      "--endpoints",     (sim.state_dir / "endpoints.json").string(),
      "--state-dir",     state.string(),
      "--listen",        "127.0.0.1:0",
      "--auto-operator", "20,0.1"};
  const int target = 200;  // the batch, killed 20 times
  const int kills = 20;
  std::mt19937 random(20261215);
  std::uniform_int_distribution<int> moment_ms(200, 4000);

  testing::CelldProcess celld;
  ASSERT_TRUE(celld.start(args, dir.path / "celld-0.log")) << celld.log_text();
  ASSERT_TRUE(celld.wait_status([](const nlohmann::json& s) { return s["ready"] == true; }, 15s)
                  .is_object());
  const ClientReply submitted = celld.client().post(
      "/api/batches",
      nlohmann::json{{"job_dir", testing::repo_job().string()}, {"replicas", target}, {"molds", 8}}
          .dump());
  ASSERT_EQ(submitted.http_status, 202) << submitted.body;
  ASSERT_EQ(celld.command("start"), 202);

  int restarts = 0;
  for (int k = 0; k < kills; ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(moment_ms(random)));
    const nlohmann::json before = celld.status();
    if (before.is_object() && before["state"] == "Complete") break;
    celld.kill_now();
    ASSERT_TRUE(celld.start(args, dir.path / ("celld-" + std::to_string(k + 1) + ".log")))
        << celld.log_text();
    ++restarts;
    const nlohmann::json back =
        celld.wait_status([](const nlohmann::json& s) { return s["ready"] == true; }, 20s);
    ASSERT_TRUE(back.is_object()) << celld.log_text();
    if (back["state"] == "Complete") break;
    ASSERT_EQ(back["state"], "Held") << back.dump(2);
    // Held means held: nothing moves on its own.
    const int shots_held = back["batch"]["shots"].get<int>();
    std::this_thread::sleep_for(300ms);
    EXPECT_EQ(celld.status()["batch"]["shots"].get<int>(), shots_held);
    ASSERT_EQ(celld.command("unhold"), 202);
    ASSERT_EQ(celld.wait_status([](const nlohmann::json& s) { return s["state"] != "Held"; },
                                20s)["state"],
              "Execute")
        << celld.status().dump(2);
  }
  const nlohmann::json done =
      celld.wait_status([](const nlohmann::json& s) { return s["state"] == "Complete"; }, 500s);
  ASSERT_EQ(done["state"], "Complete") << done.dump(2) << celld.log_text();
  celld.stop();

  EXPECT_GE(restarts, 15);
  EXPECT_EQ(done["batch"]["good"], target);
  const std::string journal = (state / "journal.sqlite").string();
  const int shots = testing::expect_shots_match(sim, journal, 20.0);
  EXPECT_EQ(testing::journal_replicas(journal).at("good"), target);
  EXPECT_GE(testing::complete_prints(sim), 8);
  EXPECT_EQ(testing::journal_steps(journal, "restart").size(), static_cast<std::size_t>(restarts));
  for (const std::string& step : testing::journal_steps(journal, "reconcile"))
    std::cout << step << "\n";
  RecordProperty("restarts", restarts);
  RecordProperty("shots", shots);
  std::cout << "restarts " << restarts << ", shots " << shots << ", faulty "
            << done["batch"]["faulty"] << ", scrapped " << done["batch"]["scrapped"] << "\n";
}

// The pid cellsim wrote into its endpoints.json.
pid_t cellsim_pid(const std::filesystem::path& state) {
  std::ifstream in(state / "endpoints.json");
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  return j.is_object() ? j.value("pid", -1) : -1;
}

TEST(CellCrashHil, CelldSimReusesTheLiveCellsimAfterAKill) {
  testing::TempDir dir;
  testing::write_job(dir.path / "job");
  const std::filesystem::path state = dir.path / "state";
  const std::vector<std::string> args = {"--sim", "--state-dir", state.string(), "--time-scale",
                                         "300",   "--listen",    "127.0.0.1:0",  "--auto-operator",
                                         "20"};
  testing::CelldProcess celld;
  ASSERT_TRUE(celld.start(args, dir.path / "celld-0.log")) << celld.log_text();
  const pid_t sim = cellsim_pid(state);
  ASSERT_GT(sim, 0);
  ASSERT_TRUE(celld.wait_status([](const nlohmann::json& s) { return s["ready"] == true; }, 15s)
                  .is_object());
  ASSERT_EQ(celld.client()
                .post("/api/batches",
                      nlohmann::json{
                          {"job_dir", (dir.path / "job").string()}, {"replicas", 4}, {"molds", 2}}
                          .dump())
                .http_status,
            202);
  ASSERT_EQ(celld.command("start"), 202);
  celld.wait_status([](const nlohmann::json& s) { return s["batch"]["shots"].get<int>() >= 1; },
                    30s);
  celld.kill_now();
  ASSERT_EQ(::kill(sim, 0), 0) << "cellsim died with celld";
  ASSERT_TRUE(celld.start(args, dir.path / "celld-1.log")) << celld.log_text();
  EXPECT_EQ(cellsim_pid(state), sim);  // the same devices, not a new simulator
  const nlohmann::json back =
      celld.wait_status([](const nlohmann::json& s) { return s["ready"] == true; }, 20s);
  ASSERT_EQ(back["state"], "Held") << back.dump(2);
  ASSERT_EQ(celld.command("unhold"), 202);
  const nlohmann::json done =
      celld.wait_status([](const nlohmann::json& s) { return s["state"] == "Complete"; }, 60s);
  EXPECT_EQ(done["state"], "Complete") << done.dump(2);
  EXPECT_EQ(done["batch"]["good"], 4);
  celld.stop();
  ::kill(sim, SIGTERM);  // the second celld reused it, so it leaves it running
  for (int i = 0; i < 100 && ::kill(sim, 0) == 0; ++i) std::this_thread::sleep_for(20ms);
}

}  // namespace
}  // namespace flexcast::cell
