// Scheduling rules from the recipe: the tilt program's cycles within the table's limits and the
// 80 % pot-life deadline, molds per tray, purge after idling, the auto-operator's faulty share.
#include <gtest/gtest.h>

#include "cell/batch/schedule.h"

namespace flexcast::cell {
namespace {

CastingRecipe recipe() {
  CastingRecipe r;
  r.shot_volume_ml = 50;
  r.flow_ml_s = 10;  // 5 s a shot
  r.pot_life_s = 600;
  r.demold_s = 1800;
  r.tilt = {5, 2, 0, 60};
  return r;
}

TEST(CellSchedule, CyclesAreDurationOverPeriodWithinTheTableLimits) {
  TiltConfig limits;
  const RockPlan plan = plan_rock(recipe(), limits, 100, 100);
  EXPECT_EQ(plan.program.cycles, 30);
  EXPECT_DOUBLE_EQ(plan.program.period_s, 2);
  EXPECT_DOUBLE_EQ(plan.end_s, 160);
  EXPECT_FALSE(plan.shortened);
  limits.max_cycles = 12;
  limits.min_period_s = 3;
  limits.max_amplitude_deg = 4;
  const RockPlan limited = plan_rock(recipe(), limits, 100, 100);
  EXPECT_EQ(limited.program.cycles, 12);
  EXPECT_DOUBLE_EQ(limited.program.period_s, 3);
  EXPECT_DOUBLE_EQ(limited.program.amplitude_deg, 4);
}

TEST(CellSchedule, TheRockEndsBefore80PercentOfThePotLifeOfTheFirstPour) {
  const TiltConfig limits;
  // First pour at 0: deadline 480 s. Starting at 450 leaves 30 s = 15 cycles of 2 s.
  const RockPlan plan = plan_rock(recipe(), limits, 0, 450);
  EXPECT_DOUBLE_EQ(plan.deadline_s, 480);
  EXPECT_TRUE(plan.shortened);
  EXPECT_EQ(plan.program.cycles, 15);
  EXPECT_LE(plan.end_s, plan.deadline_s);
  EXPECT_FALSE(plan.late);
  const RockPlan with_latency = plan_rock(recipe(), limits, 0, 450, 5);  // the command's way there
  EXPECT_EQ(with_latency.program.cycles, 12);
  EXPECT_LE(with_latency.end_s, with_latency.deadline_s);
  const RockPlan late = plan_rock(recipe(), limits, 0, 479);
  EXPECT_TRUE(late.late);
  EXPECT_EQ(late.program.cycles, 1);
}

TEST(CellSchedule, TheTiltStartDelayIsKept) {
  CastingRecipe r = recipe();
  r.tilt.start_s = 30;
  const RockPlan plan = plan_rock(r, TiltConfig{}, 100, 110);
  EXPECT_DOUBLE_EQ(plan.start_s, 130);
}

TEST(CellSchedule, ATrayHoldsNoMoreMoldsThanItCanPourAndRockInTime) {
  TiltConfig limits;
  limits.tray_capacity = 8;
  // 480 s budget - 10 s homing - 60 s rock = 410 s: the first shot plus 82 more fit.
  EXPECT_EQ(molds_per_tray(recipe(), limits, 10), 8);
  CastingRecipe slow = recipe();
  slow.flow_ml_s = 0.5;  // 100 s a shot: 1 + floor(410 / 100) = 5
  EXPECT_EQ(molds_per_tray(slow, limits, 10), 5);
  slow.flow_ml_s = 0.01;
  EXPECT_EQ(molds_per_tray(slow, limits, 10), 1);
}

TEST(CellSchedule, TheMixerIsPurgedAfterIdlingLongerThanThePotLife) {
  EXPECT_FALSE(needs_purge(-1, 5000, recipe()));  // nothing through the mixer yet
  EXPECT_FALSE(needs_purge(1000, 1600, recipe()));
  EXPECT_TRUE(needs_purge(1000, 1601, recipe()));
}

TEST(CellSchedule, TheAutoOperatorMarksTheFractionFaulty) {
  int faulty = 0;
  for (int n = 0; n < 200; ++n) faulty += auto_faulty(n, 0.1) ? 1 : 0;
  EXPECT_EQ(faulty, 20);
  for (int n = 0; n < 50; ++n) EXPECT_FALSE(auto_faulty(n, 0));
}

TEST(CellSchedule, ThePlannedFinishCountsTheRoundsStillNeeded) {
  Batch b;
  b.job.recipe = recipe();
  b.target = 16;
  b.mold_count = 8;
  b.molds.resize(8);
  for (Mold& m : b.molds) m.support_id = 1;
  for (int t = 0; t < 2; ++t) {
    Tray tray;
    tray.slots = {0, 1, 2, 3};
    b.trays.push_back(tray);
  }
  const CellConfig config;
  const double two_rounds = planned_finish_s(b, config, 0);
  b.target = 8;
  const double one_round = planned_finish_s(b, config, 0);
  EXPECT_GT(one_round, b.job.recipe.demold_s);
  EXPECT_NEAR(two_rounds, 2 * one_round, 1e-6);
  b.molds[0].support_id = 0;
  b.job.support_print_s = 3600;
  EXPECT_NEAR(planned_finish_s(b, config, 0), one_round + 3600, 1e-6);
}

}  // namespace
}  // namespace flexcast::cell
