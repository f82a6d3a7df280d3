// The dry run against timelines computed by hand from the controller's rules, and properties
// that hold for any batch: the target is met, nothing beats the lower bound, resin adds up.
#include "cell/batch/dry_run.h"

#include <gtest/gtest.h>

#include "cell/batch/schedule.h"

namespace flexcast::cell {
namespace {

/// 50 mL shots at 10 mL/s (5 s), 600 s pot life, 300 s cure, 30 rocks of 2 s from the shot.
Job hand_job() {
  Job job;
  job.recipe.shot_volume_ml = 50;
  job.recipe.ratio_a = 1;
  job.recipe.ratio_b = 1;
  job.recipe.flow_ml_s = 10;
  job.recipe.pot_life_s = 600;
  job.recipe.demold_s = 300;
  job.recipe.tilt = {10, 2, 0, 60};
  return job;
}

SupportEstimate hand_support() {
  SupportEstimate support;
  support.print_s = 100;
  support.filament_mm = 400;
  support.filament_g = 1.2;
  support.has_estimate = true;
  return support;
}

struct Expected {
  const char* kind;
  int tray;
  double open_s, begin_s, done_s;
  const char* answer;
};

void expect_timeline(const DryRunResult& r, const std::vector<Expected>& expected) {
  ASSERT_EQ(r.prompts.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    SCOPED_TRACE("prompt " + std::to_string(i + 1));
    EXPECT_EQ(r.prompts[i].kind, expected[i].kind);
    EXPECT_EQ(r.prompts[i].tray, expected[i].tray);
    EXPECT_DOUBLE_EQ(r.prompts[i].open_s, expected[i].open_s);
    EXPECT_DOUBLE_EQ(r.prompts[i].begin_s, expected[i].begin_s);
    EXPECT_DOUBLE_EQ(r.prompts[i].done_s, expected[i].done_s);
    EXPECT_EQ(r.prompts[i].answer, expected[i].answer);
  }
}

// Home 10 s; supports 10-110, 110-210; prepare 210-270; shots 270-275, 275-280; rock 280-340;
// cure to 580; both demold prompts open at 580, answered 580-610 and 610-640.
TEST(CellDryRun, OneTrayOneCycleByHand) {
  DryRunOptions options;
  options.tilt.tray_capacity = 2;
  options.molds_per_tray = 2;  // (two trays of one would finish at 605 s)
  options.ejector = true;      // no bed-clear prompt (BedClearPromptBeforeEachPrintAfterTheFirst)
  const DryRunResult r = run_dry_run(hand_job(), hand_support(), 2, 2, options);
  ASSERT_EQ(r.error, "");
  EXPECT_DOUBLE_EQ(r.makespan_s, 640);
  expect_timeline(
      r, {{"prepare", 1, 210, 210, 270, "confirm"},
          {"demold", 1, 580, 580, 610, "good"},
          {"demold", 1, 580, 610, 640, "good"}});  // opens with the first, waits for the operator
  EXPECT_EQ(r.trays, 1);
  EXPECT_EQ(r.molds_per_tray, 2);
  EXPECT_EQ(r.shots, 2);
  EXPECT_EQ(r.purges, 0);
  EXPECT_DOUBLE_EQ(r.resin_a_ml, 50);
  EXPECT_DOUBLE_EQ(r.resin_b_ml, 50);
  EXPECT_EQ(r.supports_printed, 2);
  EXPECT_DOUBLE_EQ(r.print_s, 200);
  EXPECT_DOUBLE_EQ(r.filament_mm, 800);
  // One mold's chain with trays of one: home 10 + a print 100 + prepare 60 + shot 5 + cure 300
  // + demold 30 (a tray of two would wait for both prints: 605).
  EXPECT_DOUBLE_EQ(r.lower_bound_s, 505);
}

// Two trays of one mold, every second replica faulty, molds retire after two casts, and the
// mixer idles past the pot life once (a purge of 1.5 s before the last shot).
TEST(CellDryRun, TwoTraysFaultsWearAndPurgeByHand) {
  DryRunOptions options;
  options.tilt.tray_capacity = 1;
  options.ejector = true;
  options.faulty_fraction = 0.5;
  options.wear_limit_casts = 2;
  const DryRunResult r = run_dry_run(hand_job(), hand_support(), 3, 2, options);
  ASSERT_EQ(r.error, "");
  expect_timeline(r, {{"prepare", 1, 110, 110, 170, "confirm"},
                      {"prepare", 2, 210, 210, 270, "confirm"},
                      {"demold", 1, 475, 475, 505, "good"},
                      {"prepare", 1, 505, 505, 565, "confirm"},
                      {"demold", 2, 575, 575, 605, "faulty"},
                      {"prepare", 2, 605, 605, 665, "confirm"},
                      {"demold", 1, 870, 870, 900, "good"},
                      {"demold", 2, 970, 970, 1000, "faulty"},
                      {"mold_change", 1, 1000, 1000, 1300, "confirm"},
                      {"prepare", 1, 1300, 1300, 1360, "confirm"},
                      {"demold", 1, 1666.5, 1666.5, 1696.5, "good"}});
  EXPECT_DOUBLE_EQ(r.makespan_s, 1696.5);
  EXPECT_EQ(r.replicas_good, 3);
  EXPECT_EQ(r.replicas_faulty, 2);
  EXPECT_EQ(r.shots, 5);
  EXPECT_EQ(r.purges, 1);
  EXPECT_EQ(r.mold_changes, 1);
  EXPECT_EQ(r.tray_cycles, 5);  // tray 1: 3 cycles, tray 2: 2 (at 1000 s tray 1 takes the last one)
  EXPECT_DOUBLE_EQ(r.resin_a_ml, 132.5);
  EXPECT_DOUBLE_EQ(r.resin_b_ml, 132.5);
  // Mold 1 casts three times (one mold change): 10 + 100 + 3 * 395 + 300.
  EXPECT_DOUBLE_EQ(r.lower_bound_s, 1595);
}

TEST(CellDryRun, PotLifeLimitsTheTrayAndShortensLateRocks) {
  Job job = hand_job();
  job.recipe.pot_life_s = 100;   // the rock must end 80 s after a tray's first shot
  job.recipe.tilt.start_s = 30;  // and cannot begin before 30 s
  DryRunOptions options;         // tray capacity 4
  options.molds_per_tray = 4;    // asked for, cut to what the pot life allows
  const DryRunResult r = run_dry_run(job, hand_support(), 6, 6, options);
  ASSERT_EQ(r.error, "");
  // 80 - home 10 - rock 60 leaves 10 s: the first shot and two more of 5 s.
  EXPECT_EQ(r.molds_per_tray, 3);
  EXPECT_EQ(r.trays, 2);
  EXPECT_EQ(r.tray_cycles, 2);
  EXPECT_EQ(r.rocks_shortened, 2);  // 30 to 80 s holds 25 of the 30 rocks
  EXPECT_EQ(r.replicas_good, 6);
  ASSERT_EQ(r.warnings.size(), 1u);
}

TEST(CellDryRun, EveryPlanMeetsItsTargetAndNeverBeatsItsLowerBound) {
  for (int replicas : {1, 7, 40})
    for (int molds : {1, 3, 8})
      for (int capacity : {1, 4})
        for (double faulty : {0.0, 0.2})
          for (bool one_operator : {true, false}) {
            DryRunOptions o;
            o.tilt.tray_capacity = capacity;
            o.faulty_fraction = faulty;
            o.one_operator = one_operator;
            o.wear_limit_casts = 5;
            o.supports_in_stock = molds / 2;
            SCOPED_TRACE(std::to_string(replicas) + " replicas, " + std::to_string(molds) +
                         " molds, capacity " + std::to_string(capacity));
            const DryRunResult r = run_dry_run(hand_job(), hand_support(), replicas, molds, o);
            ASSERT_EQ(r.error, "");
            EXPECT_EQ(r.replicas_good, replicas);
            EXPECT_EQ(r.shots, r.replicas_good + r.replicas_faulty);
            EXPECT_LE(r.lower_bound_s, r.makespan_s + 1e-9);
            EXPECT_GT(r.lower_bound_s, 0);
            EXPECT_EQ(r.supports_printed, molds - molds / 2);
            EXPECT_NEAR(r.resin_a_ml + r.resin_b_ml, r.shots * 50.0 + r.purges * o.purge_volume_ml,
                        1e-9);
            int demolds = 0;
            double operator_free_s = 0;
            for (const PlannedPrompt& p : r.prompts) {
              EXPECT_LE(p.open_s, p.begin_s);
              EXPECT_LE(p.begin_s, p.done_s);
              EXPECT_LE(p.done_s, r.makespan_s + 1e-9);
              if (p.kind == "demold") ++demolds;
              if (one_operator) {
                EXPECT_GE(p.begin_s, operator_free_s - 1e-9);  // one person, one prompt at a time
                operator_free_s = p.done_s;
              }
            }
            EXPECT_EQ(demolds, r.shots);
          }
}

TEST(CellDryRun, TheAutoOperatorAnswersEachPromptInItsTimeAtOnce) {
  DryRunOptions o;
  o.tilt.tray_capacity = 2;
  o.molds_per_tray = 2;
  o.ejector = true;
  o.wear_limit_casts = 1;
  o.one_operator = false;
  const DryRunResult r = run_dry_run(hand_job(), hand_support(), 4, 2, o);
  ASSERT_EQ(r.error, "");
  // Cycle 1 as in OneTrayOneCycleByHand, but both demolds run at once: 580-610. Then both molds
  // are worn: one prompt for two molds, 300 s; prepare 910-970; the mixer idled 690 s (over the
  // pot life): purge 970-971.5; shots 971.5-981.5; cure to 1281.5.
  expect_timeline(r, {{"prepare", 1, 210, 210, 270, "confirm"},
                      {"demold", 1, 580, 580, 610, "good"},
                      {"demold", 1, 580, 580, 610, "good"},
                      {"mold_change", 1, 610, 610, 910, "confirm"},
                      {"prepare", 1, 910, 910, 970, "confirm"},
                      {"demold", 1, 1281.5, 1281.5, 1311.5, "good"},
                      {"demold", 1, 1281.5, 1281.5, 1311.5, "good"}});
  EXPECT_DOUBLE_EQ(r.makespan_s, 1311.5);
  EXPECT_EQ(r.purges, 1);
  EXPECT_EQ(r.mold_changes, 2);
}

// OneTrayOneCycleByHand without an ejector: the second print waits for the operator to clear
// the bed (110-140), and everything after it moves 30 s later.
TEST(CellDryRun, BedClearPromptBeforeEachPrintAfterTheFirst) {
  DryRunOptions options;
  options.tilt.tray_capacity = 2;
  options.molds_per_tray = 2;
  const DryRunResult r = run_dry_run(hand_job(), hand_support(), 2, 2, options);
  ASSERT_EQ(r.error, "");
  EXPECT_DOUBLE_EQ(r.makespan_s, 670);
  expect_timeline(r, {{"bed_clear", 0, 110, 110, 140, "confirm"},
                      {"prepare", 1, 240, 240, 300, "confirm"},
                      {"demold", 1, 610, 610, 640, "good"},
                      {"demold", 1, 610, 640, 670, "good"}});
  EXPECT_EQ(r.prompts[0].molds, std::vector<int>{2});
  // A bed with a print on it already: the first print waits too.
  options.bed_dirty = true;
  const DryRunResult dirty = run_dry_run(hand_job(), hand_support(), 2, 2, options);
  ASSERT_GE(dirty.prompts.size(), 2u);
  EXPECT_EQ(dirty.prompts[0].kind, "bed_clear");
  EXPECT_EQ(dirty.prompts[1].kind, "bed_clear");
  EXPECT_DOUBLE_EQ(dirty.makespan_s, 700);
}

// The tray size is chosen by the plan: of every size the pot life allows, the one that finishes
// first; and the lower bound holds for every size, not only the chosen one.
TEST(CellDryRun, TheTraySizeIsTheOneThatFinishesFirst) {
  for (bool one_operator : {true, false}) {
    SCOPED_TRACE(one_operator ? "one operator" : "auto operator");
    DryRunOptions o;
    o.one_operator = one_operator;
    o.faulty_fraction = 0.1;
    const DryRunResult best = run_dry_run(hand_job(), hand_support(), 40, 8, o);
    ASSERT_EQ(best.error, "");
    double fastest_s = 1e300;
    int fastest = 0;
    for (int size = 4; size >= 1; --size) {
      o.molds_per_tray = size;
      const DryRunResult fixed = run_dry_run(hand_job(), hand_support(), 40, 8, o);
      ASSERT_EQ(fixed.error, "");
      EXPECT_EQ(fixed.molds_per_tray, size);
      EXPECT_LE(best.lower_bound_s, fixed.makespan_s + 1e-9);
      EXPECT_DOUBLE_EQ(fixed.lower_bound_s, best.lower_bound_s);
      if (fixed.makespan_s < fastest_s - 1e-9) {
        fastest_s = fixed.makespan_s;
        fastest = size;
      }
    }
    EXPECT_EQ(best.molds_per_tray, fastest);
    EXPECT_DOUBLE_EQ(best.makespan_s, fastest_s);
  }
}

TEST(CellDryRun, BadRequestsNameTheField) {
  EXPECT_NE(run_dry_run(hand_job(), hand_support(), 0, 2).error.find("replicas"),
            std::string::npos);
  EXPECT_NE(run_dry_run(hand_job(), hand_support(), 2, 0).error.find("molds"), std::string::npos);
  DryRunOptions o;
  o.faulty_fraction = 1;
  EXPECT_NE(run_dry_run(hand_job(), hand_support(), 2, 2, o).error.find("faulty_fraction"),
            std::string::npos);
  Job job = hand_job();
  job.recipe.flow_ml_s = 0;
  EXPECT_NE(run_dry_run(job, hand_support(), 2, 2).error.find("flow_ml_s"), std::string::npos);
}

TEST(CellDryRun, ReadsTheSlicersEstimateAndFilament) {
  std::string error;
  const SupportEstimate s =
      read_support_estimate(FLEXCAST_SOURCE_DIR "/tests/drivers/data/box_20x20x3.gcode", error);
  ASSERT_EQ(error, "");
  EXPECT_TRUE(s.has_estimate);
  EXPECT_DOUBLE_EQ(s.print_s, 4 * 60 + 59);
  EXPECT_DOUBLE_EQ(s.filament_mm, 398.32);
  EXPECT_DOUBLE_EQ(s.filament_cm3, 0.96);
  EXPECT_DOUBLE_EQ(s.filament_g, 0);
  read_support_estimate("/nonexistent.gcode", error);
  EXPECT_NE(error.find("/nonexistent.gcode"), std::string::npos);
}

}  // namespace
}  // namespace flexcast::cell
