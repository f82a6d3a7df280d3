#include "cell/batch/schedule.h"

#include <algorithm>
#include <cmath>

namespace flexcast::cell {

RockPlan plan_rock(const CastingRecipe& recipe, const TiltConfig& limits, double first_pour_s,
                   double now_s, double start_latency_s) {
  RockPlan plan;
  plan.program.amplitude_deg = std::min(recipe.tilt.amplitude_deg, limits.max_amplitude_deg);
  plan.program.period_s = std::max(recipe.tilt.period_s, limits.min_period_s);
  int cycles = static_cast<int>(std::lround(recipe.tilt.duration_s / plan.program.period_s));
  cycles = std::clamp(cycles, 1, limits.max_cycles);
  plan.deadline_s = first_pour_s + kRockPotLifeFraction * recipe.pot_life_s;
  plan.start_s = std::max(now_s, first_pour_s + recipe.tilt.start_s);
  const double room_s = plan.deadline_s - plan.start_s - start_latency_s;
  const int fitting = static_cast<int>(std::floor(room_s / plan.program.period_s));
  if (fitting < cycles) {
    plan.shortened = true;
    cycles = std::max(1, fitting);
    plan.late = fitting < 1;
  }
  plan.program.cycles = cycles;
  plan.end_s = plan.start_s + start_latency_s + cycles * plan.program.period_s;
  return plan;
}

double shot_duration_s(const CastingRecipe& recipe) {
  return recipe.shot_volume_ml / recipe.flow_ml_s;
}

int molds_per_tray(const CastingRecipe& recipe, const TiltConfig& limits, double home_s) {
  const double period_s = std::max(recipe.tilt.period_s, limits.min_period_s);
  const double rock_s =
      std::clamp(std::round(recipe.tilt.duration_s / period_s), 1.0, double(limits.max_cycles)) *
      period_s;
  const double budget_s =
      kRockPotLifeFraction * recipe.pot_life_s - home_s - std::max(rock_s, recipe.tilt.start_s);
  // The first shot starts the pot-life clock; the others are poured before the rock starts.
  const int fitting = 1 + static_cast<int>(std::floor(budget_s / shot_duration_s(recipe)));
  return std::clamp(fitting, 1, limits.tray_capacity);
}

bool needs_purge(double last_dispense_s, double now_s, const CastingRecipe& recipe) {
  return last_dispense_s >= 0 && now_s - last_dispense_s > recipe.pot_life_s;
}

bool auto_faulty(int n, double faulty_fraction) {
  if (faulty_fraction <= 0) return false;
  return std::floor((n + 1) * faulty_fraction) > std::floor(n * faulty_fraction);
}

double planned_finish_s(const Batch& batch, const CellConfig& config, double now_s) {
  if (batch.state == PackmlState::kComplete || batch.finished_s >= 0) return batch.finished_s;
  const CastingRecipe& r = batch.job.recipe;
  const OperatorConfig& op = config.operator_timing;
  int unprinted = 0;
  for (const Mold& mold : batch.molds)
    if (mold.support_id == 0) ++unprinted;
  const double print_s = unprinted * batch.job.support_print_s;
  const std::size_t tray_molds = batch.trays.empty() ? 1 : batch.trays.front().slots.size();
  const double rock_s = std::max(r.tilt.start_s, r.tilt.duration_s);
  const double tray_cycle_s =
      op.prepare_s + tray_molds * (shot_duration_s(r) + op.demold_s) + rock_s + r.demold_s;
  // Trays share the dispenser and the table; the rest of a cycle (cure, demold) overlaps.
  const double pour_rock_s = tray_molds * shot_duration_s(r) + rock_s;
  const int trays = std::max<int>(1, static_cast<int>(batch.trays.size()));
  const int remaining = std::max(0, batch.target - batch.count(ReplicaState::kGood));
  const int per_round = std::max(1, batch.mold_count);
  const int rounds = (remaining + per_round - 1) / per_round;
  const double round_s = std::max(tray_cycle_s, trays * pour_rock_s);
  return now_s + print_s + rounds * round_s;
}

}  // namespace flexcast::cell
