#pragma once
// `cellctl dry-run`: the batch planned as a discrete-event simulation of the controller's flow
// (controller/controller.h), with no devices and no waiting. It answers, before anyone mixes
// resin: when will the batch finish, how close is that to what no schedule can beat, how much of
// A, B and filament it takes, and when the operator is needed at the bench.
//
// The model (the same rules as the daemon, batch/schedule.h):
//
//   Starting (table homed, home_s) ─► printer: one support per mold without one, back to back,
//   each after the first behind a bed-clear prompt (unless an ejector is fitted)
//   tray (consecutive slots; of the sizes the pot life allows, molds_per_tray() of schedule.h,
//   the one whose plan finishes first, ties to the larger), once all its supports exist:
//     [mold change prompt: a mold at its wear limit] ─► prepare prompt ─► pour: one shot per mold
//     (shot_volume_ml / flow_ml_s each, a purge first if the mixer idled past the pot life; the
//     table is the tray's from its first shot) ─► rock: from max(last shot, first shot + tilt
//     start) for the recipe's cycles, cut to end by 80 % of the pot life (plan_rock) ─► table free
//     ─► cure until last shot + demold_s ─► one demold prompt per replica (good/faulty)
//     ─► next cycle with the replicas still needed, until the target of good replicas
//   operator: one person answers the open prompts oldest first, each taking its operator time
//   (or, with one_operator = false, every prompt is answered its time after it opens, once per
//   prompt whatever the molds, as `celld --auto-operator` does).
//
// The daemon calls run_dry_run() for its planned finish time, with options from its config.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cell/batch/job.h"
#include "cell/config/cell_config.h"

namespace flexcast::cell {

/// Wall time celld spends around a shot or a rock (journal commits, Modbus commands, status
/// polling), s: allowed for in a rock's plan, and DryRunOptions::host_latency_s at a time scale.
inline constexpr double kHostLatencyWallS = 0.2;

/// Options of run_dry_run; the defaults are the config file's.
struct DryRunOptions {
  OperatorConfig
      operator_timing;         ///< prepare_s per tray, demold_s per replica, mold_change_s per mold
  TiltConfig tilt;             ///< tray_capacity and the table's limits
  int wear_limit_casts = 50;   ///< casts before a mold retires (a mold change prompt)
  double faulty_fraction = 0;  ///< share of demolded replicas judged faulty (auto_faulty)
  double home_s = 10;          ///< homing the table while Starting, s
  double purge_volume_ml = 15;  ///< pushed through the mixer after idling past the pot life, mL
  int supports_in_stock = 0;    ///< supports already printed for this support.gcode
  bool one_operator = true;     ///< prompts answered one at a time by one person
  int molds_per_tray = 0;  ///< molds poured and rocked together; 0 = the size that finishes first
  bool ejector = false;    ///< an ejector clears the printer's bed (no bed-clear prompts)
  bool bed_dirty = false;  ///< a print is on the bed already (a bed-clear prompt before the first)
  double host_latency_s = 0;  ///< the host's delay around each shot and rock (journal commits,
                              ///< commands, status polling), cell s: wall s × time scale
};

/// The dry-run options of a cell configuration.
DryRunOptions dry_run_options(const CellConfig& config);

/// What support.gcode says about one print (PrusaSlicer's comments).
struct SupportEstimate {
  double print_s = 0;         ///< `; estimated printing time (normal mode)`, s (0 when absent)
  double filament_mm = 0;     ///< `; filament used [mm]`
  double filament_cm3 = 0;    ///< `; filament used [cm3]`
  double filament_g = 0;      ///< `; total filament used [g]` (or `filament used [g]`)
  bool has_estimate = false;  ///< the print-time comment was found
};

/// Reads the slicer's comments of a G-code file; `error` set when it cannot be read.
SupportEstimate read_support_estimate(const std::string& gcode_path, std::string& error);

/// One operator prompt of the plan.
struct PlannedPrompt {
  int number = 0;          ///< 1-based, in the order prompts open
  std::string kind;        ///< "bed_clear", "mold_change", "prepare" or "demold"
  int tray = 0;            ///< 1-based tray (0: the printer's bed-clear prompt)
  int cycle = 0;           ///< the tray's cycle
  std::vector<int> molds;  ///< 1-based mold slots it concerns
  double open_s = 0;       ///< when it opens, s from start
  double begin_s = 0;      ///< when the operator begins it, s
  double done_s = 0;       ///< when it is answered, s
  std::string answer;      ///< "confirm", "good" or "faulty"
};

/// The plan of a batch.
struct DryRunResult {
  std::string error;         ///< why there is no plan ("" when planned), naming the field
  double makespan_s = 0;     ///< start to Complete, s
  double lower_bound_s = 0;  ///< no schedule, of any tray size, finishes sooner (loads, chains), s
  int replicas_good = 0;     ///< good replicas at Complete (the target)
  int replicas_faulty = 0;   ///< judged faulty on the way
  int shots = 0;             ///< shots poured
  int purges = 0;            ///< mixer purges
  double resin_a_ml = 0;     ///< component A, shots and purges, mL
  double resin_b_ml = 0;     ///< component B, shots and purges, mL
  int supports_printed = 0;  ///< support prints
  double print_s = 0;        ///< printer time of all support prints, s
  double filament_mm = 0;    ///< filament of all support prints, mm
  double filament_g = 0;     ///< filament of all support prints, g
  int trays = 0;             ///< trays
  int molds_per_tray = 0;    ///< molds a tray pours back to back
  int tray_cycles = 0;       ///< casting cycles over all trays
  int mold_changes = 0;      ///< molds retired at their wear limit and replaced
  int rocks_shortened = 0;   ///< rocks cut to meet 80 % of the pot life
  double operator_busy_s = 0;          ///< operator time over all prompts, s
  std::vector<PlannedPrompt> prompts;  ///< the operator's timeline
  std::vector<std::string> warnings;   ///< what the plan assumed (no estimate, ...)
};

/// Plans `replicas` good replicas of `job` on `molds` molds.
DryRunResult run_dry_run(const Job& job, const SupportEstimate& support, int replicas, int molds,
                         const DryRunOptions& options = {});

/// The plan as JSON (`makespan_s`, `lower_bound_s`, `resin.{a_ml,b_ml}`, `support.{...}`,
/// `operator.prompts[]`, ...).
nlohmann::json dry_run_to_json(const DryRunResult& result);

}  // namespace flexcast::cell
