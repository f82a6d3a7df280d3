#pragma once
// `cellctl dry-run JOB_DIR --replicas N --molds M`: plans the batch locally with run_dry_run()
// (batch/dry_run.h) and prints it as a table, or as JSON with --json. The cell's timings come
// from --config cell.toml when given, else DryRunOptions' defaults, then the flags.

#include <iosfwd>
#include <optional>
#include <string>

#include "cell/batch/dry_run.h"

namespace CLI {
class App;
}

namespace flexcast::cell {

/// The flags of `dry-run`.
struct DryRunFlags {
  std::string job_dir;                    ///< the job folder
  int replicas = 0;                       ///< good replicas wanted
  int molds = 0;                          ///< molds
  bool as_json = false;                   ///< print JSON instead of the table
  std::string config;                     ///< celld's configuration file, for its timings
  std::optional<int> tray_capacity;       ///< molds rocked together
  std::optional<int> wear_limit;          ///< casts before a mold retires
  std::optional<double> faulty_fraction;  ///< share judged faulty
  std::optional<double> prepare_s;        ///< operator: prepare a tray, s
  std::optional<double> demold_s;         ///< operator: demold one replica, s
  std::optional<double> mold_change_s;    ///< operator: fit one new mold, s
  std::optional<int> supports_in_stock;   ///< supports already printed
  std::optional<double> auto_operator_s;  ///< every prompt answered after S s, in parallel
  std::optional<double> bed_clear_s;      ///< operator: take a print off the printer's bed, s
  bool ejector = false;                   ///< an ejector clears the bed (no bed-clear prompts)
  std::optional<int> molds_per_tray;      ///< molds poured and rocked together (default: fastest)
  std::optional<double> time_scale;       ///< plan as celld at this time scale sees the cell
};

/// Declares the flags on the `dry-run` subcommand.
void add_dry_run_flags(CLI::App& command, DryRunFlags& flags);
/// Plans and prints; returns cellctl's exit code (6 when the job cannot be read or planned).
int run_dry_run_verb(const DryRunFlags& flags, std::ostream& out, std::ostream& err);
/// The plan as the table `dry-run` prints.
std::string format_dry_run(const DryRunResult& result);

}  // namespace flexcast::cell
