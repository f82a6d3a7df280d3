#pragma once
// A cellsim on a state directory of the test's, restartable on the same TCP ports and logs (the
// printer keeps its printer.tty link), at a time scale chosen at each start: what a power cycle
// of the devices, or a cellsim restarted with another --time-scale, looks like to celld.

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "cell/controller/cell_devices.h"
#include "cell/controller/sim_launcher.h"
#include "tests/drivers/helpers/cellsim_process.h"

namespace flexcast::cell::testing {

/// A cellsim the test can kill and start again on the same ports.
class RestartableSim {
 public:
  /// A simulator on `dir` (not started yet).
  explicit RestartableSim(std::filesystem::path dir) : dir_(std::move(dir)) {}
  ~RestartableSim() {
    stop_cellsim(pid_);
    view_.state_dir.clear();  // the view does not own the directory
  }
  /// Starts cellsim with `faults` at `time_scale`; the ports of the first start are kept.
  bool start(const std::string& faults, double time_scale = 300) {
    SimOptions options;
    options.cellsim = std::string(FLEXCAST_BUILD_DIR) + "/sim/cellsim";
    options.state_dir = dir_.string();
    options.time_scale = time_scale;
    options.faults = faults;
    options.seed = 3;
    if (dispenser_port_ > 0)
      options.extra_args = {"--dispenser-port", std::to_string(dispenser_port_), "--tilt-port",
                            std::to_string(tilt_port_)};
    const SimLaunch launch = start_or_reuse_cellsim(options);
    if (!launch.error.empty()) {
      ADD_FAILURE() << launch.error;
      return false;
    }
    pid_ = launch.started;
    std::ifstream in(launch.endpoints);
    const nlohmann::json j = nlohmann::json::parse(in);
    dispenser_port_ = j["dispenser"]["tcp"]["port"].get<int>();
    tilt_port_ = j["tilt"]["tcp"]["port"].get<int>();
    return true;
  }
  /// SIGKILLs cellsim (a power cut of every device).
  void kill_now() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGKILL);
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
  }
  /// A view with the log readers of CellsimProcess.
  drivers::testing::CellsimProcess& logs() {
    view_.state_dir = dir_;
    return view_;
  }
  /// A cell configuration of these devices with its journal in `state`.
  CellConfig config(const std::filesystem::path& state) {
    CellConfig c;
    c.state_dir = state.string();
    c.molds.slots = 8;
    c.molds.wear_limit_casts = 1000;
    c.tilt.tray_capacity = 4;
    EXPECT_EQ(apply_endpoints((dir_ / "endpoints.json").string(), c), "");
    c.modbus.response_timeout_s = 0.5;  // a loaded machine answers late, not never
    c.modbus.reconnect_interval_s = 0.1;
    return c;
  }

 private:
  std::filesystem::path dir_;
  pid_t pid_ = -1;
  int dispenser_port_ = 0;
  int tilt_port_ = 0;
  drivers::testing::CellsimProcess view_;
};

}  // namespace flexcast::cell::testing
