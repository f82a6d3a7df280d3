#pragma once
// Shared by the cell tests: the small job folder of the repository, or one written in code with
// other timings (recipe.json with a dispense block, a short support.gcode that marks its start
// and end), a cellsim of this build on a fresh state directory, and a Controller on those
// devices driven on the test's own io_context.

#include <gtest/gtest.h>

#include <boost/asio/io_context.hpp>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cell/controller/cell_devices.h"
#include "cell/controller/controller.h"
#include "tests/drivers/helpers/cellsim_process.h"
#include "tests/drivers/helpers/hil.h"

namespace flexcast::cell::testing {

/// The support G-code's first and last commands: one pair per complete print in the log.
inline constexpr const char* kSupportStart = "M117 FlexCast support";
/// See kSupportStart.
inline constexpr const char* kSupportEnd = "M117 FlexCast support done";

/// Timings of the test recipe.
struct TestRecipe {
  double shot_volume_ml = 20;   ///< A+B per shot, mL
  double ratio_a = 2;           ///< parts of A
  double ratio_b = 1;           ///< parts of B
  double flow_ml_s = 10;        ///< mL/s
  double pot_life_s = 1800;     ///< s
  double demold_s = 600;        ///< s
  double tilt_period_s = 2;     ///< s
  double tilt_duration_s = 40;  ///< s
  int support_moves = 20;       ///< G1 lines in support.gcode
};

/// A fresh temporary directory, removed with the object.
class TempDir {
 public:
  TempDir() {
    char pattern[] = "/tmp/flexcast-cell-XXXXXX";
    path = mkdtemp(pattern);
  }
  ~TempDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path, ignored);
  }
  std::filesystem::path path;  ///< the directory
};

/// Writes recipe.json and support.gcode into `dir`.
inline void write_job(const std::filesystem::path& dir, const TestRecipe& r = {}) {
  std::filesystem::create_directories(dir);
  const nlohmann::json recipe = {
      {"format", "flexcast.recipe/1"},
      {"cavity_volume_ml", r.shot_volume_ml * 0.9},
      {"pour_channel_volume_ml", r.shot_volume_ml * 0.1},
      {"vent_volume_ml", 0.0},
      {"resin", {{"name", "test resin"}, {"mix_ratio_by_volume", {r.ratio_a, r.ratio_b}}}},
      {"pot_life_s", r.pot_life_s},
      {"demold_s", r.demold_s},
      {"tilt",
       {{"amplitude_deg", 5.0},
        {"period_s", r.tilt_period_s},
        {"start_s", 0.0},
        {"duration_s", r.tilt_duration_s}}},
      {"dispense",
       {{"shot_volume_ml", r.shot_volume_ml},
        {"ratio_a", r.ratio_a},
        {"ratio_b", r.ratio_b},
        {"flow_ml_s", r.flow_ml_s}}}};
  std::ofstream(dir / "recipe.json") << recipe.dump(2);
  std::ofstream gcode(dir / "support.gcode");
  gcode << "; estimated printing time (normal mode) = 1m 0s\n"
        << kSupportStart << "\nM104 S200\nM140 S50\nG28\nG90\nM83\nM109 S200\n";
  for (int i = 0; i < r.support_moves; ++i)
    gcode << "G1 X" << 10 + (i % 5) * 4 << " Y" << 10 + (i / 5) * 4 << " E0.5 F3000\n";
  gcode << "M400\nM104 S0\nM140 S0\n" << kSupportEnd << "\n";
}

/// The small job folder kept in the repository (tests/cell/data/sample_job: 20 mL shots at
/// 10 mL/s, 2:1, pot life 1800 s, cure 600 s, 40 s of rocking, a one-minute support of 20 moves),
/// what the full-size batch tests and bench/cell run; write_job() varies it for the others.
inline std::filesystem::path repo_job() {
  return std::filesystem::path(FLEXCAST_SOURCE_DIR) / "tests" / "cell" / "data" / "sample_job";
}

/// Rows of a CSV log (header dropped), split at commas.
inline std::vector<std::vector<std::string>> csv_rows(const std::vector<std::string>& lines) {
  std::vector<std::vector<std::string>> rows;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    std::vector<std::string> cells;
    std::stringstream line(lines[i]);
    std::string cell;
    while (std::getline(line, cell, ',')) cells.push_back(cell);
    if (!cells.empty()) rows.push_back(cells);
  }
  return rows;
}

/// A configuration for a cellsim's devices and a journal in `state_dir`.
inline CellConfig sim_config(const drivers::testing::CellsimProcess& sim,
                             const std::filesystem::path& state_dir, int molds = 8) {
  CellConfig config;
  config.state_dir = state_dir.string();
  config.molds.slots = molds;
  config.molds.wear_limit_casts = 1000;
  config.tilt.tray_capacity = 4;
  config.operator_timing.prepare_s = 20;
  config.operator_timing.demold_s = 20;
  const std::string error = apply_endpoints((sim.state_dir / "endpoints.json").string(), config);
  EXPECT_EQ(error, "");
  config.modbus.response_timeout_s = 0.5;  // a loaded machine answers late, not never
  config.modbus.reconnect_interval_s = 0.1;
  return config;
}

using drivers::testing::run_until;

/// A controller with its devices on one io_context.
struct CellUnderTest {
  /// Builds and opens the controller; fails the test when the journal cannot be opened.
  CellUnderTest(const CellConfig& config, std::optional<AutoOperator> auto_operator)
      : devices(io, config) {
    ControllerOptions options;
    options.config = config;
    options.auto_operator = auto_operator;
    controller = std::make_unique<Controller>(io, devices, options);
    controller->subscribe([this](const nlohmann::json& e) { events.push_back(e); });
    std::string error;
    EXPECT_TRUE(controller->open(error)) << error;
  }
  ~CellUnderTest() {
    controller->close();
    devices.deactivate();
    io.run_for(std::chrono::milliseconds(20));
  }
  /// The PackML state name ("Idle" without a batch).
  std::string state() const { return controller->status()["state"].get<std::string>(); }
  /// Runs until the state is `name` (or the limit passes).
  bool wait_state(const std::string& name, std::chrono::milliseconds limit) {
    return run_until(
        io, [&] { return controller->ready() && state() == name; }, limit);
  }
  /// Sends a command and returns its HTTP-like status.
  int command(const std::string& name) { return controller->command(name).http_status; }

  boost::asio::io_context io;              ///< the cell's one io_context
  CellDevices devices;                     ///< the drivers
  std::unique_ptr<Controller> controller;  ///< the controller under test
  std::vector<nlohmann::json> events;      ///< every event seen
};

}  // namespace flexcast::cell::testing
