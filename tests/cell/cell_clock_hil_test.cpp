// celld reattaching to a cellsim restarted with another time scale: the cell's timeline goes on
// from where it was (never backwards), and a cure that was running when celld went down ends
// at the cell time it was due, neither cut short nor stretched.
#include <gtest/gtest.h>

#include "tests/cell/helpers/cell_fixture.h"
#include "tests/cell/helpers/journal_check.h"
#include "tests/cell/helpers/restartable_sim.h"

namespace flexcast::cell {
namespace {

using namespace std::chrono_literals;
using testing::CellUnderTest;

constexpr double kCureS = 1800;  // long enough to outlast the restart at either scale

TEST(CellClockHil, ACellsimRestartedAtAnotherTimeScaleKeepsTheDeadlines) {
  testing::TempDir dir;
  testing::TestRecipe recipe;
  recipe.demold_s = kCureS;
  recipe.pot_life_s = 3600;
  testing::write_job(dir.path / "job", recipe);
  const std::filesystem::path state = dir.path / "state";
  std::filesystem::create_directories(state);
  testing::RestartableSim sim(dir.path / "sim");
  ASSERT_TRUE(sim.start("", 300));
  double before_s = 0;
  double cure_due_s = 0;
  {
    CellUnderTest cell(sim.config(state), AutoOperator{20, 0});
    ASSERT_TRUE(testing::run_until(
        cell.io, [&] { return cell.controller->ready(); }, 10s));
    ASSERT_EQ(
        cell.controller
            ->submit({{"job_dir", (dir.path / "job").string()}, {"replicas", 2}, {"molds", 2}})
            .http_status,
        202);
    ASSERT_EQ(cell.command("start"), 202);
    ASSERT_TRUE(testing::run_until(
        cell.io, [&] { return cell.controller->batch()->trays.at(0).phase == TrayPhase::kCure; },
        60s))
        << cell.controller->status().dump(2);
    cure_due_s = cell.controller->batch()->trays.at(0).last_pour_s + kCureS;
    before_s = cell.controller->clock().now_s();
  }  // celld goes away with the batch curing
  sim.kill_now();
  ASSERT_TRUE(sim.start("", 60));  // the devices come back five times slower
  const CellConfig config = sim.config(state);
  ASSERT_DOUBLE_EQ(config.time_scale, 60);
  CellUnderTest cell(config, AutoOperator{20, 0});
  ASSERT_TRUE(cell.wait_state("Held", 20s)) << cell.controller->status().dump(2);
  const double resumed_s = cell.controller->clock().now_s();
  EXPECT_GE(resumed_s, before_s);  // the timeline goes on, never back
  EXPECT_LT(resumed_s, cure_due_s) << "the cure looks over before it could be";
  EXPECT_EQ(cell.controller->clock().time_scale(), 60);
  ASSERT_EQ(cell.command("unhold"), 202);
  ASSERT_TRUE(cell.wait_state("Complete", 90s)) << cell.controller->status().dump(2);
  const Batch& batch = *cell.controller->batch();
  int demolds = 0;
  for (const auto& [id, prompt] : batch.prompts) {
    if (prompt.kind != PromptKind::kDemold) continue;
    ++demolds;
    const double poured_s = batch.replicas.at(prompt.replica_id).poured_s;
    EXPECT_GE(prompt.created_s, poured_s + kCureS - 1e-6) << "demolded before the cure was over";
    // At scale 60 the wake-up may be late by a loaded machine's few wall seconds, not by the
    // 4/5 of the timeline a clock rebased on the new scale alone would lose.
    EXPECT_LT(prompt.created_s, poured_s + kCureS + 600) << "the cure was stretched";
  }
  EXPECT_EQ(demolds, 2);
  EXPECT_EQ(cell.controller->status()["batch"]["good"], 2);
  EXPECT_FALSE(testing::journal_steps(config.journal_path(), "clock").empty());
}

}  // namespace
}  // namespace flexcast::cell
