#include "cell/batch/dry_run.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <fstream>
#include <functional>
#include <optional>
#include <queue>
#include <set>

#include "cell/batch/schedule.h"
#include "drivers/printer/gcode_job.h"

namespace flexcast::cell {

namespace {

/// A tray of the simulation (the controller's Tray, reduced to what timing needs).
struct SimTray {
  enum class Phase { kSupports, kMoldChange, kPrepare, kPour, kRock, kCure, kDemold, kIdle };
  int index = 0;
  std::vector<int> slots;
  Phase phase = Phase::kSupports;
  int cycle = 0;
  std::vector<int> cycle_slots;
  int poured = 0;            ///< shots of this cycle done
  int unjudged = 0;          ///< demold prompts of this cycle not answered
  double first_pour_s = -1;  ///< this cycle's first shot
  double last_pour_s = 0;    ///< this cycle's last shot end
  bool busy = false;         ///< a shot or the rock of this tray is running
};

/// An event: at `time_s`, run `fire`; `sequence` keeps equal times in the order they were set.
struct Event {
  double time_s;
  long sequence;
  std::function<void()> fire;
  bool operator>(const Event& other) const {
    return time_s != other.time_s ? time_s > other.time_s : sequence > other.sequence;
  }
};

/// The discrete-event simulation of one batch.
class DryRun {
 public:
  DryRun(const Job& job, const SupportEstimate& support, int replicas, int molds, int per_tray,
         const DryRunOptions& options)
      : recipe_(job.recipe),
        support_(support),
        target_(replicas),
        options_(options),
        has_support_(molds, false),
        casts_(molds, 0) {
    for (int slot = 0; slot < std::min(molds, options.supports_in_stock); ++slot)
      has_support_[slot] = true;
    result_.molds_per_tray = per_tray;
    for (int first = 0; first < molds; first += result_.molds_per_tray) {
      SimTray tray;
      tray.index = static_cast<int>(trays_.size());
      for (int slot = first; slot < std::min(molds, first + result_.molds_per_tray); ++slot)
        tray.slots.push_back(slot);
      trays_.push_back(tray);
    }
    result_.trays = static_cast<int>(trays_.size());
  }

  DryRunResult run() {
    now_s_ = options_.home_s;  // Starting: the table is homed
    pump();
    constexpr long kMaxEvents = 50'000'000;
    long fired = 0;
    while (!complete() && !events_.empty() && ++fired < kMaxEvents) {
      Event event = events_.top();
      events_.pop();
      now_s_ = event.time_s;
      event.fire();
      pump();
    }
    if (!complete()) {
      result_.error = "the plan stalls at " + std::to_string(now_s_) + " s with " +
                      std::to_string(good_) + " of " + std::to_string(target_) + " good replicas";
      return result_;
    }
    result_.makespan_s = now_s_;
    result_.replicas_good = good_;
    result_.replicas_faulty = faulty_;
    const double a = recipe_.ratio_a / (recipe_.ratio_a + recipe_.ratio_b);
    const double resin_ml =
        result_.shots * recipe_.shot_volume_ml + result_.purges * options_.purge_volume_ml;
    result_.resin_a_ml = resin_ml * a;
    result_.resin_b_ml = resin_ml - result_.resin_a_ml;
    result_.print_s = result_.supports_printed * support_.print_s;
    result_.filament_mm = result_.supports_printed * support_.filament_mm;
    result_.filament_g = result_.supports_printed * support_.filament_g;
    return result_;
  }

 private:
  using Phase = SimTray::Phase;

  void at(double time_s, std::function<void()> fire) {
    events_.push(Event{time_s, sequence_++, std::move(fire)});
  }

  bool complete() const { return good_ >= target_ && in_progress_ == 0 && !printing_; }

  /// What the controller's pump does: printer, every tray in order, the operator.
  void pump() {
    advance_printer();
    for (SimTray& tray : trays_) advance_tray(tray);
    advance_operator();
  }

  void advance_printer() {
    if (printing_ || bed_prompt_open_) return;
    const auto slot = std::find(has_support_.begin(), has_support_.end(), false);
    if (slot == has_support_.end()) return;
    if (bed_dirty_ && !options_.ejector) {
      bed_prompt_open_ = true;
      return open_prompt("bed_clear", -1, {static_cast<int>(slot - has_support_.begin())});
    }
    bed_dirty_ = true;
    printing_ = true;
    at(now_s_ + support_.print_s, [this, index = slot - has_support_.begin()] {
      printing_ = false;
      has_support_[index] = true;
      ++result_.supports_printed;
    });
  }

  int needed_now() const {
    int planned = 0;
    for (const SimTray& t : trays_)
      if (t.phase == Phase::kMoldChange || t.phase == Phase::kPrepare || t.phase == Phase::kPour)
        planned += static_cast<int>(t.cycle_slots.size()) - t.poured;
    return target_ - good_ - in_progress_ - planned;
  }

  void advance_tray(SimTray& tray) {
    if (tray.busy) return;
    switch (tray.phase) {
      case Phase::kSupports:
        if (std::all_of(tray.slots.begin(), tray.slots.end(),
                        [&](int s) { return has_support_[s]; }))
          begin_cycle(tray);
        break;
      case Phase::kPour:
        pour_step(tray);
        break;
      case Phase::kRock:
        rock_step(tray);
        break;
      case Phase::kCure:
        cure_step(tray);
        break;
      case Phase::kDemold:
        if (tray.unjudged == 0) begin_cycle(tray);
        break;
      case Phase::kIdle:
        if (needed_now() > 0) begin_cycle(tray);
        break;
      case Phase::kMoldChange:
      case Phase::kPrepare:
        break;  // the operator's answer moves on
    }
  }

  void begin_cycle(SimTray& tray) {
    const int needed = std::min<int>(needed_now(), static_cast<int>(tray.slots.size()));
    tray.poured = 0;
    tray.first_pour_s = -1;
    if (needed <= 0) {
      tray.phase = Phase::kIdle;
      tray.cycle_slots.clear();
      return;
    }
    ++tray.cycle;
    ++result_.tray_cycles;
    tray.cycle_slots.assign(tray.slots.begin(), tray.slots.begin() + needed);
    std::vector<int> worn;
    for (int slot : tray.cycle_slots)
      if (casts_[slot] >= options_.wear_limit_casts) worn.push_back(slot);
    if (!worn.empty()) {
      tray.phase = Phase::kMoldChange;
      open_prompt("mold_change", tray.index, worn);
    } else {
      tray.phase = Phase::kPrepare;
      open_prompt("prepare", tray.index, tray.cycle_slots);
    }
  }

  void pour_step(SimTray& tray) {
    if (table_owner_ != -1 && table_owner_ != tray.index) return;
    if (dispensing_) return;
    if (tray.poured == static_cast<int>(tray.cycle_slots.size())) {
      tray.phase = Phase::kRock;
      return rock_step(tray);
    }
    table_owner_ = tray.index;
    dispensing_ = true;
    if (needs_purge(last_dispense_s_, now_s_, recipe_)) {
      ++result_.purges;
      return at(now_s_ + options_.purge_volume_ml / recipe_.flow_ml_s, [this] {
        dispensing_ = false;
        last_dispense_s_ = now_s_;
      });
    }
    if (tray.first_pour_s < 0) tray.first_pour_s = now_s_;
    tray.busy = true;
    at(now_s_ + shot_duration_s(recipe_) + options_.host_latency_s, [this, &tray] {
      dispensing_ = false;
      tray.busy = false;
      last_dispense_s_ = tray.last_pour_s = now_s_;
      ++casts_[tray.cycle_slots[tray.poured]];
      ++tray.poured;
      ++result_.shots;
      ++in_progress_;
    });
  }

  void rock_step(SimTray& tray) {
    const RockPlan plan =
        plan_rock(recipe_, options_.tilt, tray.first_pour_s, now_s_, options_.host_latency_s);
    if (plan.start_s > now_s_ + 1e-9) return wake_at(plan.start_s);
    if (plan.shortened) ++result_.rocks_shortened;
    tray.busy = true;
    at(plan.end_s, [this, &tray] {
      tray.busy = false;
      tray.phase = Phase::kCure;
      table_owner_ = -1;
    });
  }

  void cure_step(SimTray& tray) {
    const double due_s = tray.last_pour_s + recipe_.demold_s;
    if (now_s_ < due_s - 1e-9) return wake_at(due_s);
    tray.phase = Phase::kDemold;
    tray.unjudged = tray.poured;
    for (int i = 0; i < tray.poured; ++i) open_prompt("demold", tray.index, {tray.cycle_slots[i]});
  }

  void wake_at(double time_s) {
    if (wakes_.insert(time_s).second) at(time_s, [this, time_s] { wakes_.erase(time_s); });
  }

  /// Opens a prompt of tray `tray` (-1: the printer's) about `slots`.
  void open_prompt(const std::string& kind, int tray, const std::vector<int>& slots) {
    PlannedPrompt prompt;
    prompt.number = static_cast<int>(result_.prompts.size()) + 1;
    prompt.kind = kind;
    prompt.tray = tray + 1;
    prompt.cycle = tray >= 0 ? trays_[tray].cycle : 0;
    for (int slot : slots) prompt.molds.push_back(slot + 1);
    prompt.open_s = now_s_;
    result_.prompts.push_back(prompt);
    open_.push_back({prompt.number - 1, tray, slots});
  }

  double operator_time_s(const PlannedPrompt& prompt) const {
    const OperatorConfig& op = options_.operator_timing;
    if (prompt.kind == "prepare") return op.prepare_s;
    if (prompt.kind == "demold") return op.demold_s;
    if (prompt.kind == "bed_clear") return op.bed_clear_s;
    // One person fits the molds one by one; the auto-operator answers any prompt in its time.
    return op.mold_change_s *
           (options_.one_operator ? static_cast<double>(prompt.molds.size()) : 1.0);
  }

  void advance_operator() {
    while (!open_.empty() && (!options_.one_operator || !operator_busy_)) {
      const OpenPrompt next = open_.front();
      open_.pop_front();
      PlannedPrompt& prompt = result_.prompts[next.prompt];
      prompt.begin_s = now_s_;
      prompt.done_s = now_s_ + operator_time_s(prompt);
      result_.operator_busy_s += prompt.done_s - prompt.begin_s;
      operator_busy_ = true;
      at(prompt.done_s, [this, next] { answer(next); });
    }
  }

  struct OpenPrompt {
    int prompt;
    int tray;
    std::vector<int> slots;
  };
  void answer(const OpenPrompt& open) {
    operator_busy_ = false;
    PlannedPrompt& prompt = result_.prompts[open.prompt];
    if (prompt.kind == "bed_clear") {
      prompt.answer = "confirm";
      bed_prompt_open_ = bed_dirty_ = false;
      return;
    }
    SimTray& tray = trays_[open.tray];
    if (prompt.kind == "demold") {
      const bool faulty = auto_faulty(judged_++, options_.faulty_fraction);
      prompt.answer = faulty ? "faulty" : "good";
      (faulty ? faulty_ : good_) += 1;
      --in_progress_;
      --tray.unjudged;
      return;
    }
    prompt.answer = "confirm";
    if (prompt.kind == "prepare") {
      tray.phase = Phase::kPour;
      return;
    }
    for (int slot : open.slots) casts_[slot] = 0;
    result_.mold_changes += static_cast<int>(open.slots.size());
    tray.phase = Phase::kPrepare;
    open_prompt("prepare", tray.index, tray.cycle_slots);
  }

  const CastingRecipe& recipe_;
  const SupportEstimate& support_;
  const int target_;
  const DryRunOptions& options_;
  std::vector<bool> has_support_;
  std::vector<int> casts_;
  std::vector<SimTray> trays_;
  std::priority_queue<Event, std::vector<Event>, std::greater<Event>> events_;
  std::set<double> wakes_;
  std::deque<OpenPrompt> open_;
  DryRunResult result_;
  double now_s_ = 0;
  long sequence_ = 0;
  bool printing_ = false, dispensing_ = false, operator_busy_ = false;
  bool bed_dirty_ = options_.bed_dirty, bed_prompt_open_ = false;
  int table_owner_ = -1;
  double last_dispense_s_ = -1;
  int good_ = 0, faulty_ = 0, in_progress_ = 0, judged_ = 0;
};

/// The shots that reach `target` good replicas when auto_faulty judges them (floor(S f) faulty).
int shots_needed(int target, double faulty_fraction) {
  int shots = target;
  while (shots - static_cast<int>(std::floor(shots * faulty_fraction)) < target) ++shots;
  return shots;
}

/// A time no schedule beats: the largest of the printer's load, one mold's chain of casting
/// cycles, the operator's work (one operator) and the table's occupancy, each from Starting.
double lower_bound_s(const Job& job, const SupportEstimate& support, int target, int molds,
                     const DryRunOptions& o, int per_tray) {
  const CastingRecipe& r = job.recipe;
  const OperatorConfig& op = o.operator_timing;
  const int shots = shots_needed(target, o.faulty_fraction);
  const int stock = std::clamp(o.supports_in_stock, 0, molds);
  // n prints back to back, each after the first (or every one, on a dirty bed) behind a bed clear.
  const auto printing_s = [&](int prints) {
    const int clears = o.ejector || prints <= 0 ? 0 : prints - (o.bed_dirty ? 0 : 1);
    return prints * support.print_s + clears * o.operator_timing.bed_clear_s;
  };
  const double first_tray_ready_s = printing_s(std::max(0, std::min(per_tray, molds) - stock));
  const double printer_s = printing_s(molds - stock);
  // One mold's cycles: the most loaded mold casts ceil(shots / molds) times.
  const int casts = (shots + molds - 1) / molds;
  const double cycle_s = op.prepare_s + shot_duration_s(r) + r.demold_s + op.demold_s;
  const double chain_s =
      first_tray_ready_s + casts * cycle_s + ((casts - 1) / o.wear_limit_casts) * op.mold_change_s;
  // The table is a tray's from its first shot to the end of its rock.
  double rock_s = 1e300;
  for (int n = 1; n <= per_tray; ++n)
    rock_s = std::min(
        rock_s, plan_rock(r, o.tilt, 0, n * shot_duration_s(r)).end_s - n * shot_duration_s(r));
  const int tray_cycles = (shots + per_tray - 1) / per_tray;
  const double table_s = first_tray_ready_s + op.prepare_s + shots * shot_duration_s(r) +
                         tray_cycles * rock_s + op.demold_s;
  const int changes = std::max(0, (shots + o.wear_limit_casts - 1) / o.wear_limit_casts - molds);
  const double operator_s = o.one_operator ? first_tray_ready_s + tray_cycles * op.prepare_s +
                                                 shots * op.demold_s + changes * op.mold_change_s
                                           : 0;
  return o.home_s + std::max({printer_s, chain_s, table_s, operator_s});
}

/// Of the tray sizes up to `most` (or the one asked for), the plan that finishes first (ties to
/// the larger trays: fewer rocks and prompts); the first size's error when none can be planned.
DryRunResult fastest_plan(const Job& job, const SupportEstimate& support, int replicas, int molds,
                          int most, const DryRunOptions& options) {
  const int asked = std::min(options.molds_per_tray, most);
  const int smallest = asked > 0 ? asked : 1;
  std::optional<DryRunResult> best, first_error;
  for (int per_tray = asked > 0 ? asked : most; per_tray >= smallest; --per_tray) {
    DryRunResult plan = DryRun(job, support, replicas, molds, per_tray, options).run();
    if (!plan.error.empty()) {
      if (!first_error) first_error = std::move(plan);
    } else if (!best || plan.makespan_s < best->makespan_s - 1e-9) {
      best = std::move(plan);
    }
  }
  return best ? std::move(*best) : std::move(*first_error);
}

/// The first thing wrong with the request or the options, naming the field; "" when fine.
std::string check_request(const Job& job, int replicas, int molds, const DryRunOptions& o) {
  const OperatorConfig& op = o.operator_timing;
  if (replicas < 1) return "replicas: must be at least 1";
  if (molds < 1) return "molds: must be at least 1";
  if (!(o.faulty_fraction >= 0 && o.faulty_fraction < 1))
    return "faulty_fraction: must be in [0, 1)";
  if (o.tilt.tray_capacity < 1) return "tray_capacity: must be at least 1";
  if (o.wear_limit_casts < 1) return "wear_limit_casts: must be at least 1";
  if (!(op.prepare_s >= 0) || !(op.demold_s >= 0) || !(op.mold_change_s >= 0))
    return "operator timing: prepare_s, demold_s and mold_change_s must be 0 or more";
  if (!(o.home_s >= 0) || !(o.purge_volume_ml >= 0))
    return "home_s and purge_volume_ml must be 0 or more";
  const CastingRecipe& r = job.recipe;
  if (!(r.shot_volume_ml > 0) || !(r.flow_ml_s > 0))
    return "dispense: shot_volume_ml and flow_ml_s must be positive";
  if (!(r.demold_s > 0) || !(r.pot_life_s > 0))
    return "recipe: pot_life_s and demold_s must be positive";
  return "";
}

/// The number after `key` in `line` ("; filament used [mm] = 398.32"), if the line has it.
bool number_after(const std::string& line, const std::string& key, double& value) {
  const auto at = line.find(key);
  if (at == std::string::npos || line.find(';') > at) return false;
  const auto equals = line.find('=', at + key.size());
  if (equals == std::string::npos) return false;
  try {
    value = std::stod(line.substr(equals + 1));
  } catch (const std::exception&) {
    return false;
  }
  return true;
}

}  // namespace

DryRunOptions dry_run_options(const CellConfig& config) {
  DryRunOptions options;
  options.ejector = config.printer.ejector;
  options.operator_timing = config.operator_timing;
  options.tilt = config.tilt;
  options.wear_limit_casts = config.molds.wear_limit_casts;
  options.purge_volume_ml = config.dispenser.purge_volume_ml;
  return options;
}

SupportEstimate read_support_estimate(const std::string& gcode_path, std::string& error) {
  SupportEstimate estimate;
  error.clear();
  std::ifstream in(gcode_path);
  if (!in) {
    error = gcode_path + ": cannot read";
    return estimate;
  }
  const std::string time_key = "estimated printing time (normal mode) =";
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] != ';') continue;
    if (const auto at = line.find(time_key); at != std::string::npos) {
      if (auto s = drivers::parse_slicer_duration(line.substr(at + time_key.size()))) {
        estimate.print_s = *s;
        estimate.has_estimate = true;
      }
      continue;
    }
    number_after(line, "filament used [mm]", estimate.filament_mm) ||
        number_after(line, "filament used [cm3]", estimate.filament_cm3) ||
        number_after(line, "filament used [g]", estimate.filament_g);
  }
  return estimate;
}

DryRunResult run_dry_run(const Job& job, const SupportEstimate& support, int replicas, int molds,
                         const DryRunOptions& options) {
  if (std::string why = check_request(job, replicas, molds, options); !why.empty()) {
    DryRunResult refused;
    refused.error = why;
    return refused;
  }
  const int most = std::min(molds, molds_per_tray(job.recipe, options.tilt, options.home_s));
  DryRunResult result = fastest_plan(job, support, replicas, molds, most, options);
  if (!result.error.empty()) return result;
  result.lower_bound_s = 1e300;
  for (int per_tray = 1; per_tray <= most; ++per_tray)
    result.lower_bound_s = std::min(
        result.lower_bound_s, lower_bound_s(job, support, replicas, molds, options, per_tray));
  if (!support.has_estimate)
    result.warnings.push_back("support.gcode has no print-time estimate: support prints count as " +
                              std::to_string(support.print_s) + " s");
  if (result.rocks_shortened > 0)
    result.warnings.push_back(std::to_string(result.rocks_shortened) +
                              " rock(s) cut short to end by 80 % of the pot life");
  return result;
}

nlohmann::json dry_run_to_json(const DryRunResult& r) {
  using nlohmann::json;
  if (!r.error.empty()) return {{"error", r.error}};
  json prompts = json::array();
  for (const PlannedPrompt& p : r.prompts)
    prompts.push_back({{"number", p.number},
                       {"kind", p.kind},
                       {"tray", p.tray},
                       {"cycle", p.cycle},
                       {"molds", p.molds},
                       {"open_s", p.open_s},
                       {"begin_s", p.begin_s},
                       {"done_s", p.done_s},
                       {"answer", p.answer}});
  return {{"makespan_s", r.makespan_s},
          {"lower_bound_s", r.lower_bound_s},
          {"replicas", {{"good", r.replicas_good}, {"faulty", r.replicas_faulty}}},
          {"shots", r.shots},
          {"purges", r.purges},
          {"resin", {{"a_ml", r.resin_a_ml}, {"b_ml", r.resin_b_ml}}},
          {"support",
           {{"prints", r.supports_printed},
            {"print_s", r.print_s},
            {"filament_mm", r.filament_mm},
            {"filament_g", r.filament_g}}},
          {"trays",
           {{"count", r.trays},
            {"molds_per_tray", r.molds_per_tray},
            {"cycles", r.tray_cycles},
            {"rocks_shortened", r.rocks_shortened}}},
          {"mold_changes", r.mold_changes},
          {"operator", {{"busy_s", r.operator_busy_s}, {"prompts", prompts}}},
          {"warnings", r.warnings}};
}

}  // namespace flexcast::cell
