#pragma once
// celld's command line: --config, or --sim / --endpoints for the simulated cell, and the
// overrides (--state-dir, --listen), parsed with CLI11. Parsing only; celld_main.cpp runs the
// daemon.

#include <optional>
#include <string>

#include "cell/config/cell_config.h"
#include "cell/controller/controller.h"

namespace flexcast::cell {

/// What celld was asked to do.
struct CelldOptions {
  std::string config_path;     ///< --config FILE ("" = built-in defaults)
  bool sim = false;            ///< --sim: start (or reuse) cellsim on the state directory
  std::string endpoints_path;  ///< --endpoints FILE: attach to a running cellsim
  std::string state_dir;       ///< --state-dir DIR (overrides the configuration)
  std::string listen;          ///< --listen HOST:PORT (overrides the configuration)
  double time_scale = 1;       ///< --time-scale K (with --sim)
  std::string faults;          ///< --faults SPEC (with --sim)
  long seed = 1;               ///< --seed N (with --sim)
  std::optional<AutoOperator> auto_operator;  ///< --auto-operator S[,FAULTY]
  bool help = false;                          ///< --help
};

/// Outcome of parse_celld_options().
struct CelldOptionsParse {
  CelldOptions options;  ///< valid when error is empty
  std::string error;     ///< a usage error for stderr
};

/// Parses argv (CLI11; a flag given twice keeps its last value).
CelldOptionsParse parse_celld_options(int argc, char** argv);
/// The usage synopsis, printed after a usage error.
const char* celld_usage();
/// The --help text: every flag with its unit and default, the synopsis and the exit codes.
std::string celld_help();
/// The configuration from the file (or defaults) with the command line's overrides applied;
/// the device endpoints still come from --sim / --endpoints when given. "" or what is wrong.
std::string build_cell_config(const CelldOptions& options, CellConfig& config);

}  // namespace flexcast::cell
