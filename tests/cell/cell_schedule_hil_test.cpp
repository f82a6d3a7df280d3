// Scheduling from the recipe, end to end against cellsim: the tray's rock ends before 80 % of
// the pot life of its first pour (checked on the devices' own clocks), the mixer is purged after
// idling longer than the pot life, and a mold at its wear limit is replaced after a prompt while
// its support is reused.
#include <gtest/gtest.h>

#include "tests/cell/helpers/cell_fixture.h"
#include "tests/cell/helpers/journal_check.h"

namespace flexcast::cell {
namespace {

using namespace std::chrono_literals;
using testing::CellUnderTest;

TEST(CellScheduleHil, RockDeadlinePurgeAndMoldWear) {
  testing::TempDir dir;
  testing::TestRecipe recipe;
  recipe.pot_life_s = 250;       // rock deadline 200 s after the first shot
  recipe.tilt_duration_s = 600;  // longer than that: the rock is shortened
  recipe.demold_s = 500;         // the mixer idles past the pot life between cycles
  recipe.support_moves = 5;
  testing::write_job(dir.path / "job", recipe);
  drivers::testing::CellsimProcess sim;
  ASSERT_TRUE(sim.start({"--time-scale", "100", "--seed", "2"})) << sim.stderr_text();
  CellConfig config = testing::sim_config(sim, dir.path / "state", 2);
  config.tilt.tray_capacity = 2;
  config.molds.wear_limit_casts = 1;  // every mold retires after one cast
  std::filesystem::create_directories(config.state_dir);
  CellUnderTest cell(config, AutoOperator{10, 0});
  ASSERT_TRUE(testing::run_until(
      cell.io, [&] { return cell.controller->ready(); }, 10s));
  ASSERT_EQ(cell.controller
                ->submit({{"job_dir", (dir.path / "job").string()}, {"replicas", 4}, {"molds", 2}})
                .http_status,
            202);
  ASSERT_EQ(cell.command("start"), 202);
  ASSERT_TRUE(cell.wait_state("Complete", 90s)) << cell.controller->status().dump(2);
  EXPECT_EQ(cell.controller->status()["batch"]["good"], 4);

  // The rocks, on the devices' clock: each ends by 80 % of the pot life of its tray's first shot.
  const auto shots = testing::csv_rows(sim.log_lines("dispenser_shots.csv"));
  std::vector<std::vector<std::string>> rocks;
  for (const auto& row : testing::csv_rows(sim.log_lines("tilt_moves.csv")))
    if (row.at(1) == "rock") rocks.push_back(row);
  // A 600 s rock never fits the deadline, so a tray holds one mold (molds_per_tray): two trays.
  ASSERT_EQ(shots.size(), 4u);
  ASSERT_EQ(rocks.size(), 4u);
  for (std::size_t k = 0; k < rocks.size(); ++k) {
    double first_pour_s = -1;  // the tray's shot: the last one before the rock
    for (const auto& shot : shots)
      if (std::stod(shot.at(3)) <= std::stod(rocks[k].at(4))) first_pour_s = std::stod(shot.at(3));
    ASSERT_GE(first_pour_s, 0);
    EXPECT_LE(std::stod(rocks[k].at(5)), first_pour_s + 0.8 * recipe.pot_life_s) << "rock " << k;
    EXPECT_EQ(rocks[k].at(6), "done");
  }
  const std::string journal = config.journal_path();
  int shortened = 0;
  for (const std::string& step : testing::journal_steps(journal, "rock"))
    shortened += step.find("shortened") != std::string::npos ? 1 : 0;
  EXPECT_EQ(shortened, 4);
  // The second cycles came after a cure: the mixer was purged before their first shot.
  const auto purges = testing::journal_steps(journal, "purge");
  ASSERT_GE(purges.size(), 2u);  // journalled before each purge, and its result after
  EXPECT_EQ(purges.size() % 2, 0u);
  for (std::size_t i = 1; i < purges.size(); i += 2) EXPECT_EQ(purges[i], "done");
  // Both molds were replaced once, on their own supports; two supports were printed.
  Db db(journal);
  Statement molds = db.prepare("SELECT generation, support_id FROM molds ORDER BY slot");
  std::set<std::int64_t> supports;
  while (molds.step()) {
    EXPECT_EQ(molds.integer(0), 2);
    supports.insert(molds.integer(1));
  }
  EXPECT_EQ(supports.size(), 2u);
  EXPECT_EQ(testing::complete_prints(sim), 2);
  testing::expect_shots_match(sim, journal, recipe.shot_volume_ml);
}

// A "print" entry of the journal's step log: its cell time and detail.
struct PrintStep {
  double time_s;
  std::string detail;
};
std::vector<PrintStep> print_steps(const std::string& journal) {
  Db db(journal);
  Statement s = db.prepare("SELECT time_s, detail FROM steps WHERE kind='print' ORDER BY id");
  std::vector<PrintStep> steps;
  while (s.step()) steps.push_back({s.real(0), s.text(1)});
  return steps;
}

// Runs a batch of 3 replicas on 3 molds (three support prints) against `sim`.
void run_three_prints(drivers::testing::CellsimProcess& sim, const std::filesystem::path& job,
                      const std::filesystem::path& state, bool ejector, CellConfig& config) {
  config = testing::sim_config(sim, state, 3);
  config.tilt.tray_capacity = 3;
  config.printer.ejector = ejector;
  std::filesystem::create_directories(config.state_dir);
  CellUnderTest cell(config, AutoOperator{10, 0});
  ASSERT_TRUE(testing::run_until(
      cell.io, [&] { return cell.controller->ready(); }, 10s));
  ASSERT_EQ(cell.controller->submit({{"job_dir", job.string()}, {"replicas", 3}, {"molds", 3}})
                .http_status,
            202);
  ASSERT_EQ(cell.command("start"), 202);
  ASSERT_TRUE(cell.wait_state("Complete", 90s)) << cell.controller->status().dump(2);
}

TEST(CellScheduleHil, TheOperatorClearsTheBedBeforeEachPrintAfterTheFirst) {
  testing::TempDir dir;
  testing::TestRecipe recipe;
  recipe.support_moves = 5;
  testing::write_job(dir.path / "job", recipe);
  drivers::testing::CellsimProcess sim;
  ASSERT_TRUE(sim.start({"--time-scale", "300", "--seed", "4"})) << sim.stderr_text();
  CellConfig config;
  run_three_prints(sim, dir.path / "job", dir.path / "state", false, config);
  if (HasFatalFailure()) return;
  Db db(config.journal_path());
  Statement p = db.prepare(
      "SELECT created_s, answered_s, answer FROM prompts WHERE kind='bed_clear' ORDER BY id");
  std::vector<std::pair<double, double>> clears;
  while (p.step()) {
    EXPECT_EQ(p.text(2), "confirm");
    clears.push_back({p.real(0), p.real(1)});
  }
  const std::vector<PrintStep> steps = print_steps(config.journal_path());
  std::vector<double> started, printed;
  for (const PrintStep& step : steps) {
    if (step.detail.find("started") != std::string::npos) started.push_back(step.time_s);
    if (step.detail.find(" printed") != std::string::npos) printed.push_back(step.time_s);
  }
  ASSERT_EQ(started.size(), 3u);
  ASSERT_EQ(printed.size(), 3u);
  ASSERT_EQ(clears.size(), 2u);  // none before the first print
  for (std::size_t k = 0; k < clears.size(); ++k) {
    EXPECT_GE(clears[k].first, printed[k] - 1e-6) << "asked while print " << k + 1 << " ran";
    EXPECT_LE(clears[k].second, started[k + 1] + 1e-6) << "print " << k + 2 << " on a full bed";
  }
  EXPECT_EQ(testing::complete_prints(sim), 3);

  // With an ejector fitted nobody is asked (a fresh journal: its supports are printed again).
  run_three_prints(sim, dir.path / "job", dir.path / "state-ejector", true, config);
  if (HasFatalFailure()) return;
  Db ejected(config.journal_path());
  Statement none = ejected.prepare("SELECT COUNT(*) FROM prompts WHERE kind='bed_clear'");
  ASSERT_TRUE(none.step());
  EXPECT_EQ(none.integer(0), 0);
  EXPECT_EQ(testing::complete_prints(sim), 6);
}

}  // namespace
}  // namespace flexcast::cell
