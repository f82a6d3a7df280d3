// Emergency stop of the whole simulated cell (cellsim over its pty and Modbus TCP) while the
// printer's command queue is full, a shot is pouring and the table rocks: every device stops,
// fast, and nothing runs afterwards.
#include "drivers/emergency_stop.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <boost/asio/io_context.hpp>
#include <optional>

#include "drivers/dispenser/modbus_dispenser.h"
#include "drivers/printer/marlin_host.h"
#include "drivers/tilt/modbus_tilt_table.h"
#include "tests/drivers/helpers/cellsim_process.h"
#include "tests/drivers/helpers/hil.h"
#include "tests/drivers/helpers/sim_cell.h"

namespace flexcast::drivers {
namespace {

using namespace std::chrono_literals;
using testing::run_until;

const std::error_code kPending = make_error_code(DriverError::kBusy);

// The three devices of cellsim on their own links (pty, two Modbus TCP ports), activated and
// the table homed.
class DriversEmergencyStopHil : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(sim.start({"--time-scale", "1", "--advanced-ok"})) << sim.stderr_text();
    testing::SimCellOptions options;
    options.printer.start_wait_s = 0.1;
    options.printer.window_lines = 4;
    options.bus.response_timeout_s = 0.1;
    options.dispenser.poll_interval_s = 0.05;
    options.tilt.poll_interval_s = 0.05;
    cell.emplace(io, sim, options);
    printer = &cell->printer;
    dispenser = &cell->dispenser;
    tilt = &cell->tilt;
    ASSERT_NO_FATAL_FAILURE(activate_and_home());
  }

  void activate_and_home() {
    const std::error_code activated = cell->activate(io, 5s);
    ASSERT_FALSE(activated) << activated.message();
    bool homed = false;
    tilt->home([&](std::error_code ec) { homed = !ec; });
    ASSERT_TRUE(run_until(
        io, [&] { return homed; }, 10s));
  }

  // The printer heats (M109 blocks) with its command queue full behind it, a shot pours and the
  // table rocks.
  void start_everything() {
    printer->stream(make_gcode_job({"M104 S200", "M109 S200", "G28", "G1 X10 F3000", "G1 X20",
                                    "G1 X30", "G1 X40", "G1 X50", "G1 X60"}),
                    [&](std::error_code ec, const JobSummary&) { job_result = ec; });
    ShotRequest shot;
    shot.shot_id = 1;
    shot.volume_ml = 100;
    shot.flow_ml_per_s = 10;
    dispenser->shot(shot, [&](std::error_code ec, const ShotResult&) { shot_result = ec; });
    tilt->rock({5, 2, 50}, [&](std::error_code ec) { rock_result = ec; });
    ASSERT_TRUE(run_until(
        io,
        [&] {
          return dispenser->read().state == DispenserState::kDosing &&
                 tilt->read().state == TiltState::kRocking && printer->read().link.lines_sent >= 6;
        },
        5s));
    const auto executed_before = sim.log_lines("printer_executed.gcode");
    ASSERT_EQ(std::find(executed_before.begin(), executed_before.end(), "G28"),
              executed_before.end())
        << "the queue should still be blocked behind M109";
  }

  testing::CellsimProcess sim;
  boost::asio::io_context io;
  std::optional<testing::SimCell> cell;
  MarlinHost* printer = nullptr;         // the cell's
  ModbusDispenser* dispenser = nullptr;  // the cell's
  ModbusTiltTable* tilt = nullptr;       // the cell's
  std::error_code job_result = kPending;
  std::error_code shot_result = kPending;
  std::error_code rock_result = kPending;
};

TEST_F(DriversEmergencyStopHil, StopsPrinterShotAndTableInParallel) {
  ASSERT_NO_FATAL_FAILURE(start_everything());
  EmergencyStopReport report;
  bool stopped = false;
  const auto start = std::chrono::steady_clock::now();
  emergency_stop_all({printer, dispenser, tilt}, [&](const EmergencyStopReport& r) {
    report = r;
    stopped = true;
  });
  ASSERT_TRUE(run_until(
      io, [&] { return stopped; }, 2s));
  EXPECT_TRUE(report.all_delivered());
  // The bench (bench/drivers) holds the 50 ms target; here a loaded CI machine gets slack.
  EXPECT_LT(report.total_ms, 250.0);
  // The devices really stopped: M112 executed by the firmware, the shot logged as stopped.
  ASSERT_TRUE(run_until(
      io,
      [&] {
        const auto log = sim.log_lines("printer_executed.gcode");
        const auto shots = sim.log_lines("dispenser_shots.csv");
        return std::find(log.begin(), log.end(), "M112") != log.end() && shots.size() == 2;
      },
      2s));
  const double effect_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  EXPECT_LT(effect_ms, 400.0);
  RecordProperty("estop_total_ms", std::to_string(report.total_ms));
  EXPECT_NE(sim.log_lines("dispenser_shots.csv")[1].find(",stopped"), std::string::npos);
  ASSERT_TRUE(run_until(
      io, [&] { return rock_result != kPending; }, 2s));
  EXPECT_EQ(rock_result, make_error_code(DriverError::kAborted));
  EXPECT_EQ(tilt->read().state, TiltState::kEstopped);
  EXPECT_EQ(job_result, make_error_code(DriverError::kAborted));
  EXPECT_EQ(printer->read().state, PrinterState::kHalted);
  // Nothing queued in the printer runs after the stop.
  testing::run_for(io, 500ms);
  const auto executed = sim.log_lines("printer_executed.gcode");
  EXPECT_EQ(executed.back(), "M112");
  EXPECT_EQ(std::find(executed.begin(), executed.end(), "G28"), executed.end());
}

}  // namespace
}  // namespace flexcast::drivers
