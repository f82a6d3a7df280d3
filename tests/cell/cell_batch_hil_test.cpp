// End to end against cellsim (real drivers, real SQLite file, scaled time): the batch of
// 200 replicas of the repository's sample job on 8 molds, under the drivers' fault mix, ends with
// exactly 200 good replicas, and the devices' own logs agree with the journal shot for shot.
#include <gtest/gtest.h>

#include "tests/cell/helpers/cell_fixture.h"
#include "tests/cell/helpers/journal_check.h"

namespace flexcast::cell {
namespace {

using namespace std::chrono_literals;
using testing::CellUnderTest;

constexpr int kTarget = 200;
constexpr const char* kTimeScale = "300";

TEST(CellBatchHil, FaultMixBatchEndsWithExactlyTheTarget) {
  testing::TempDir dir;
  drivers::testing::CellsimProcess sim;
  ASSERT_TRUE(sim.start({"--time-scale", kTimeScale, "--seed", "5", "--faults",
                         "printer.corrupt=0.02,printer.drop_ok=0.01,dispenser.drop_response=0.05,"
                         "tilt.drop_response=0.03"}))
      << sim.stderr_text();
  const CellConfig config = testing::sim_config(sim, dir.path / "state");
  std::filesystem::create_directories(config.state_dir);
  CellUnderTest cell(config, AutoOperator{20, 0.1});
  ASSERT_TRUE(testing::run_until(
      cell.io, [&] { return cell.controller->ready(); }, 10s));
  const ApiOutcome submitted = cell.controller->submit(
      {{"job_dir", testing::repo_job().string()}, {"replicas", kTarget}, {"molds", 8}});
  ASSERT_EQ(submitted.http_status, 202) << submitted.error;
  ASSERT_EQ(cell.command("start"), 202);
  const nlohmann::json at_start = cell.controller->status();
  const double predicted_s =
      at_start["batch"]["planned_finish_s"].get<double>() - at_start["time_s"].get<double>();
  EXPECT_GT(predicted_s, 0);
  ASSERT_TRUE(cell.wait_state("Complete", 500s)) << cell.controller->status().dump(2) << "\n"
                                                 << cell.controller->prompts().dump(2);

  const nlohmann::json batch = cell.controller->status()["batch"];
  EXPECT_EQ(batch["good"], kTarget);
  EXPECT_GE(batch["faulty"].get<int>(), 20);  // 10 % of the (about 222) demolded replicas
  const int shots = testing::expect_shots_match(sim, config.journal_path(), 20.0);
  EXPECT_EQ(shots, batch["shots"].get<int>());
  EXPECT_EQ(testing::complete_prints(sim), 8);
  EXPECT_EQ(testing::started_prints(sim), 8);
  const auto replicas = testing::journal_replicas(config.journal_path());
  EXPECT_EQ(replicas.at("good"), kTarget);
  const double makespan_s = batch["finished_s"].get<double>() - batch["started_s"].get<double>();
  EXPECT_EQ(batch["planned_finish_s"], batch["finished_s"]);
  RecordProperty("makespan_cell_s", std::to_string(makespan_s));
  RecordProperty("predicted_cell_s", std::to_string(predicted_s));
  std::cout << "makespan " << makespan_s << " cell s (dry run at start: " << predicted_s
            << " s), shots " << shots << ", faulty " << batch["faulty"] << "\n";
}

}  // namespace
}  // namespace flexcast::cell
