// Hardware-in-the-loop: the dispenser and the tilt table on one RTU line (cellsim's pty, 19200
// 8E1), sharing one ModbusBus as on real RS-485. Both are polled every 0.25 s while a shot pours
// and the table rocks; stops still get through at once.
#include <gtest/gtest.h>

#include <boost/asio/io_context.hpp>

#include "drivers/dispenser/modbus_dispenser.h"
#include "drivers/emergency_stop.h"
#include "drivers/tilt/modbus_tilt_table.h"
#include "tests/drivers/helpers/cellsim_process.h"
#include "tests/drivers/helpers/hil.h"

namespace flexcast::drivers {
namespace {

using namespace std::chrono_literals;
using testing::run_until;

ModbusBusOptions rtu_line(const testing::CellsimProcess& sim) {
  ModbusBusOptions options;
  options.endpoint.kind = ModbusEndpoint::Kind::kRtu;
  options.endpoint.device = sim.modbus_rtu_link;
  options.endpoint.baud = 19200;
  options.endpoint.parity = 'E';
  options.response_timeout_s = 0.2;
  options.reconnect_interval_s = 0.1;
  return options;
}

TEST(DriversSharedRtuLineHil, StopsGetThroughWhileBothDevicesArePolledAndBusy) {
  testing::CellsimProcess sim;
  ASSERT_TRUE(sim.start({"--time-scale", "10"})) << sim.stderr_text();
  ASSERT_FALSE(sim.modbus_rtu_link.empty());
  boost::asio::io_context io;
  ModbusBus line(io, rtu_line(sim));
  line.start();
  ModbusDispenserOptions dispenser_options;
  dispenser_options.slave_id = sim.dispenser_unit;
  ModbusDispenser dispenser(io, line, dispenser_options);  // polled every 0.25 s
  ModbusTiltTableOptions tilt_options;
  tilt_options.slave_id = sim.tilt_unit;
  tilt_options.poll_interval_s = 0.25;
  ModbusTiltTable tilt(io, line, tilt_options);
  int activated = 0;
  auto count = [&](std::error_code ec) {
    EXPECT_FALSE(ec) << ec.message();
    ++activated;
  };
  dispenser.activate(count);
  tilt.activate(count);
  ASSERT_TRUE(run_until(
      io, [&] { return activated == 2; }, 5s));
  bool homed = false;
  tilt.home([&](std::error_code ec) { homed = !ec; });
  ASSERT_TRUE(run_until(
      io, [&] { return homed; }, 10s));

  std::error_code shot_result = make_error_code(DriverError::kBusy);
  ShotResult shot_summary;
  ShotRequest shot;
  shot.shot_id = dispenser.read().last_shot_id + 1;
  shot.volume_ml = 300;  // 30 device s = 3 wall s
  shot.flow_ml_per_s = 10;
  dispenser.shot(shot, [&](std::error_code ec, const ShotResult& r) {
    shot_result = ec;
    shot_summary = r;
  });
  std::error_code rock_result = make_error_code(DriverError::kBusy);
  tilt.rock({5, 2, 50}, [&](std::error_code ec) { rock_result = ec; });
  ASSERT_TRUE(run_until(
      io,
      [&] {
        return dispenser.read().state == DispenserState::kDosing &&
               tilt.read().state == TiltState::kRocking;
      },
      5s));
  testing::run_for(io, 500ms);  // both keep polling (and the shot waits) on the one line

  EmergencyStopReport report;
  bool stopped = false;
  emergency_stop_all({nullptr, &dispenser, &tilt}, [&](const EmergencyStopReport& r) {
    report = r;
    stopped = true;
  });
  ASSERT_TRUE(run_until(
      io, [&] { return stopped; }, 2s));
  EXPECT_TRUE(report.all_delivered());
  // A stop waits for at most the transaction on the wire (about 40 ms at 19200 baud), then goes.
  EXPECT_LT(report.dispenser.latency_ms, 150.0);
  EXPECT_LT(report.tilt.latency_ms, 150.0);
  ASSERT_TRUE(run_until(
      io,
      [&] {
        return shot_result != make_error_code(DriverError::kBusy) &&
               rock_result != make_error_code(DriverError::kBusy);
      },
      3s));
  EXPECT_EQ(shot_result, make_error_code(DriverError::kShortShot));
  EXPECT_GT(shot_summary.dispensed_ml, 0);
  EXPECT_EQ(rock_result, make_error_code(DriverError::kAborted));
  const ModbusBusStats stats = line.stats();
  EXPECT_EQ(stats.timeouts, 0u);
  EXPECT_GT(stats.wire_bytes, 0u);
}

}  // namespace
}  // namespace flexcast::drivers
