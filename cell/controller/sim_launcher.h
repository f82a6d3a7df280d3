#pragma once
// `celld --sim`: starts cellsim on the state directory, or reuses the one that runs there (it
// holds DIR/cellsim.lock and has written DIR/endpoints.json), so a celld that was killed comes
// back to the same devices.

#include <sys/types.h>

#include <string>
#include <vector>

namespace flexcast::cell {

/// How cellsim is started.
struct SimOptions {
  std::string cellsim;                  ///< the binary
  std::string state_dir;                ///< --state-dir
  double time_scale = 1;                ///< --time-scale
  std::string faults;                   ///< --faults ("" = none)
  long seed = 1;                        ///< --seed
  double wait_s = 15;                   ///< how long to wait for endpoints.json, s
  std::vector<std::string> extra_args;  ///< more cellsim options (e.g. fixed Modbus ports)
};

/// Outcome of start_or_reuse_cellsim().
struct SimLaunch {
  std::string endpoints;  ///< DIR/endpoints.json
  pid_t started = -1;     ///< pid of the cellsim this call started (-1 = reused a live one)
  std::string error;      ///< why it failed
};

/// Reuses the live cellsim of the state directory or starts one (in its own session, so it
/// survives a killed celld) and waits for its endpoints.json.
SimLaunch start_or_reuse_cellsim(const SimOptions& options);
/// The cellsim next to this celld (the build tree's sim/cellsim, or one beside it), else "cellsim".
std::string find_cellsim();
/// Stops a cellsim this process started (SIGTERM, then waits).
void stop_cellsim(pid_t pid);

}  // namespace flexcast::cell
