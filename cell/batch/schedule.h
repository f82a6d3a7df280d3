#pragma once
// Scheduling rules taken from the recipe and the cell's limits: the tilt program of a tray
// (cycles = duration_s / period_s within the table's limits, ending before 80 % of the pot life
// of the tray's first pour), how many molds a tray may pour for that to hold, when the mixer
// needs a purge, which demolded replicas the auto-operator marks faulty, and the planned finish.

#include "cell/batch/batch_model.h"
#include "cell/config/cell_config.h"
#include "drivers/tilt/tilt_table.h"

namespace flexcast::cell {

/// Fraction of the pot life of a tray's first pour by which its tilt program must end.
inline constexpr double kRockPotLifeFraction = 0.8;

/// A tray's rocking program and when it runs.
struct RockPlan {
  drivers::RockProgram program;  ///< what the table runs
  double start_s = 0;            ///< cell time it starts, s
  double end_s = 0;              ///< cell time it ends, s
  double deadline_s = 0;         ///< first pour + 80 % of the pot life, s
  bool shortened = false;        ///< fewer cycles than the recipe asks, to meet the deadline
  bool late = false;             ///< even one cycle ends after the deadline
};

/// Plans the rock of a tray whose first shot was at `first_pour_s`, starting no sooner than
/// `now_s`; `start_latency_s` is how long the command takes to reach the table (it is planned to
/// end in time).
RockPlan plan_rock(const CastingRecipe& recipe, const TiltConfig& limits, double first_pour_s,
                   double now_s, double start_latency_s = 0);
/// Seconds one shot takes on the pump (volume / flow), s.
double shot_duration_s(const CastingRecipe& recipe);
/// Most molds a tray can pour back to back and still rock before the deadline (≥ 1, ≤ capacity).
int molds_per_tray(const CastingRecipe& recipe, const TiltConfig& limits, double home_s);
/// True when the mixer has stood idle longer than the pot life since `last_dispense_s`.
bool needs_purge(double last_dispense_s, double now_s, const CastingRecipe& recipe);
/// True when the `n`-th demold (0-based) is one the auto-operator marks faulty (fraction f).
bool auto_faulty(int n, double faulty_fraction);
/// Cell time the batch should finish, from its state now (the shared timing model), s.
double planned_finish_s(const Batch& batch, const CellConfig& config, double now_s);

}  // namespace flexcast::cell
