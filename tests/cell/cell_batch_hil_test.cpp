// End to end against cellsim (real drivers, real SQLite file, scaled time): a batch of replicas
// on 8 molds under the drivers' fault mix ends with exactly the target of good replicas, and the
// devices' own logs agree with the journal.
#include <gtest/gtest.h>

#include "helpers/cell_fixture.h"
#include "helpers/journal_check.h"

namespace flexcast::cell {
namespace {

using namespace std::chrono_literals;
using testing::CellUnderTest;

TEST(CellBatchHil, FaultMixBatchEndsWithExactlyTheTarget) {
  testing::TempDir dir;
  testing::write_job(dir.path / "job");
  drivers::testing::CellsimProcess sim;
  ASSERT_TRUE(sim.start({"--time-scale", "300", "--seed", "5", "--faults",
                         "printer.corrupt=0.02,printer.drop_ok=0.01,dispenser.drop_response=0.05,"
                         "tilt.drop_response=0.03"}))
      << sim.stderr_text();
  const CellConfig config = testing::sim_config(sim, dir.path / "state");
  std::filesystem::create_directories(config.state_dir);
  CellUnderTest cell(config, AutoOperator{20, 0.1});
  ASSERT_TRUE(testing::run_until(
      cell.io, [&] { return cell.controller->ready(); }, 10s));
  const ApiOutcome submitted = cell.controller->submit(
      {{"job_dir", (dir.path / "job").string()}, {"replicas", 24}, {"molds", 8}});
  ASSERT_EQ(submitted.http_status, 202) << submitted.error;
  ASSERT_EQ(cell.command("start"), 202);
  const nlohmann::json at_start = cell.controller->status();
  const double predicted_s =
      at_start["batch"]["planned_finish_s"].get<double>() - at_start["time_s"].get<double>();
  EXPECT_GT(predicted_s, 0);
  ASSERT_TRUE(cell.wait_state("Complete", 150s)) << cell.controller->status().dump(2) << "\n"
                                                 << cell.controller->prompts().dump(2);

  const nlohmann::json batch = cell.controller->status()["batch"];
  EXPECT_EQ(batch["good"], 24);
  EXPECT_GE(batch["faulty"].get<int>(), 2);  // 10 % of the demolded replicas
  const int shots = testing::expect_shots_match(sim, config.journal_path(), 20.0);
  EXPECT_EQ(shots, batch["shots"].get<int>());
  EXPECT_EQ(testing::complete_prints(sim), 8);
  EXPECT_EQ(testing::started_prints(sim), 8);
  const auto replicas = testing::journal_replicas(config.journal_path());
  EXPECT_EQ(replicas.at("good"), 24);
  const double makespan_s = batch["finished_s"].get<double>() - batch["started_s"].get<double>();
  EXPECT_EQ(batch["planned_finish_s"], batch["finished_s"]);
  RecordProperty("makespan_cell_s", std::to_string(makespan_s));
  RecordProperty("predicted_cell_s", std::to_string(predicted_s));
  std::cout << "makespan " << makespan_s << " cell s (dry run at start: " << predicted_s
            << " s), shots " << shots << ", faulty " << batch["faulty"] << "\n";
}

}  // namespace
}  // namespace flexcast::cell
