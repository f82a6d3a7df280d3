#include "cell/cellctl/cellctl_dry_run.h"

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <ostream>

#include "cell/cellctl/cellctl_format.h"
#include "cell/cellctl/cellctl_verbs.h"

namespace flexcast::cell {

namespace {

std::string clock_time(double seconds) {
  const long total = std::lround(std::max(0.0, seconds));
  char text[32];
  std::snprintf(text, sizeof text, "%ld:%02ld:%02ld", total / 3600, total % 3600 / 60, total % 60);
  return text;
}

std::string slots(const std::vector<int>& molds) {
  std::string text;
  for (int m : molds) text.append(text.empty() ? "" : ",").append(std::to_string(m));
  return text;
}

/// DryRunOptions from --config (or the defaults) and the flags; "" or what is wrong.
std::string options_from(const DryRunFlags& f, DryRunOptions& o) {
  if (!f.config.empty()) {
    const ConfigResult read = read_cell_config(f.config, false);
    if (!read.error.empty()) return read.error;
    o = dry_run_options(read.config);
  }
  if (f.tray_capacity) o.tilt.tray_capacity = *f.tray_capacity;
  if (f.wear_limit) o.wear_limit_casts = *f.wear_limit;
  if (f.faulty_fraction) o.faulty_fraction = *f.faulty_fraction;
  if (f.prepare_s) o.operator_timing.prepare_s = *f.prepare_s;
  if (f.demold_s) o.operator_timing.demold_s = *f.demold_s;
  if (f.mold_change_s) o.operator_timing.mold_change_s = *f.mold_change_s;
  if (f.supports_in_stock) o.supports_in_stock = *f.supports_in_stock;
  if (f.bed_clear_s) o.operator_timing.bed_clear_s = *f.bed_clear_s;
  if (f.ejector) o.ejector = true;
  if (f.molds_per_tray) o.molds_per_tray = *f.molds_per_tray;
  if (f.time_scale) {
    if (!(*f.time_scale > 0)) return "--time-scale: must be positive";
    o.host_latency_s = kHostLatencyWallS * *f.time_scale;
  }
  if (f.auto_operator_s) {
    o.one_operator = false;
    o.operator_timing.prepare_s = o.operator_timing.demold_s = o.operator_timing.mold_change_s =
        o.operator_timing.bed_clear_s = *f.auto_operator_s;
  }
  return "";
}

}  // namespace

void add_dry_run_flags(CLI::App& command, DryRunFlags& f) {
  command.add_option("JOB_DIR", f.job_dir, "job folder (recipe.json, support.gcode)")->required();
  command.add_option("--replicas", f.replicas, "good replicas wanted")->required();
  command.add_option("--molds", f.molds, "molds to cast with")->required();
  command.add_flag("--json", f.as_json, "print the plan as JSON");
  command.add_option("--config", f.config,
                     "celld's cell.toml, for tray capacity, wear limit and operator timings");
  command.add_option("--tray-capacity", f.tray_capacity, "molds rocked together (default 4)");
  command.add_option("--wear-limit", f.wear_limit, "casts before a mold is replaced (default 50)");
  command.add_option("--faulty", f.faulty_fraction, "share of replicas judged faulty (default 0)");
  command.add_option("--prepare-s", f.prepare_s, "operator seconds to prepare a tray (default 60)");
  command.add_option("--demold-s", f.demold_s,
                     "operator seconds to demold one replica (default 30)");
  command.add_option("--mold-change-s", f.mold_change_s,
                     "operator seconds to fit a new mold (default 300)");
  command.add_option("--supports-in-stock", f.supports_in_stock,
                     "supports already printed (default 0)");
  command.add_option(
      "--auto-operator", f.auto_operator_s,
      "plan as celld --auto-operator S does: every prompt answered S s after it opens");
  command.add_option("--bed-clear-s", f.bed_clear_s,
                     "operator seconds to take a print off the printer's bed (default 30)");
  command.add_flag("--ejector", f.ejector, "an ejector clears the bed: no bed-clear prompts");
  command.add_option("--time-scale", f.time_scale,
                     "plan as celld on a cell at this time scale: the host's wall time around "
                     "each shot and rock counts K times");
  command.add_option("--molds-per-tray", f.molds_per_tray,
                     "molds poured and rocked together (default: the size that finishes first)");
}

std::string format_dry_run(const DryRunResult& r) {
  char line[256];
  std::string text;
  auto add = [&](const char* label, const std::string& value) {
    std::snprintf(line, sizeof line, "%-16s %s\n", label, value.c_str());
    text += line;
  };
  add("makespan",
      format_duration(r.makespan_s) + " (" + std::to_string(std::lround(r.makespan_s)) + " s)");
  std::snprintf(line, sizeof line, "%s (%ld s; the plan is %+.1f %% over it)",
                format_duration(r.lower_bound_s).c_str(), std::lround(r.lower_bound_s),
                r.lower_bound_s > 0 ? 100 * (r.makespan_s / r.lower_bound_s - 1) : 0.0);
  add("lower bound", line);
  add("replicas", std::to_string(r.replicas_good) + " good, " + std::to_string(r.replicas_faulty) +
                      " faulty, " + std::to_string(r.shots) + " shots, " +
                      std::to_string(r.purges) + " purges");
  std::snprintf(line, sizeof line, "A %.1f ml, B %.1f ml", r.resin_a_ml, r.resin_b_ml);
  add("resin", line);
  std::snprintf(line, sizeof line, "%d prints, %s, %.0f mm (%.1f g) of filament",
                r.supports_printed, format_duration(r.print_s).c_str(), r.filament_mm,
                r.filament_g);
  add("supports", line);
  add("trays", std::to_string(r.trays) + " of up to " + std::to_string(r.molds_per_tray) +
                   " molds, " + std::to_string(r.tray_cycles) + " cycles, " +
                   std::to_string(r.rocks_shortened) + " rocks shortened");
  add("mold changes", std::to_string(r.mold_changes));
  add("operator", format_duration(r.operator_busy_s) + " busy over " +
                      std::to_string(r.prompts.size()) + " prompts");
  for (const std::string& w : r.warnings) add("warning", w);
  text += "\n   #  OPENS     BEGINS    DONE      KIND         TRAY  CYCLE  MOLDS      ANSWER\n";
  for (const PlannedPrompt& p : r.prompts) {
    std::snprintf(line, sizeof line, "%4d  %-9s %-9s %-9s %-12s %-5d %-6d %-10s %s\n", p.number,
                  clock_time(p.open_s).c_str(), clock_time(p.begin_s).c_str(),
                  clock_time(p.done_s).c_str(), p.kind.c_str(), p.tray, p.cycle,
                  slots(p.molds).c_str(), p.answer.c_str());
    text += line;
  }
  return text;
}

int run_dry_run_verb(const DryRunFlags& flags, std::ostream& out, std::ostream& err) {
  DryRunOptions options;
  if (const std::string why = options_from(flags, options); !why.empty()) {
    err << "cellctl: " << why << "\n";
    return kExitUsage;
  }
  const JobLoad load = load_job(flags.job_dir);
  if (!load.error.empty()) {
    err << "cellctl: " << load.error << "\n";
    return kExitJob;
  }
  std::string error;
  const SupportEstimate support = read_support_estimate(load.job.support_gcode, error);
  if (!error.empty()) {
    err << "cellctl: " << error << "\n";
    return kExitJob;
  }
  const DryRunResult result = run_dry_run(load.job, support, flags.replicas, flags.molds, options);
  if (!result.error.empty()) {
    err << "cellctl: cannot plan " << flags.job_dir << ": " << result.error << "\n";
    return kExitJob;
  }
  if (flags.as_json)
    out << dry_run_to_json(result).dump(2) << "\n";
  else
    out << format_dry_run(result);
  return kExitOk;
}

}  // namespace flexcast::cell
