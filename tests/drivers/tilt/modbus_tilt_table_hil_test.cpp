// Hardware-in-the-loop tests of the tilt-table driver against the real cellsim binary over
// Modbus TCP: homing, moves, rocks and stops under lost replies, e-stop, drive faults.
#include <gtest/gtest.h>

#include <algorithm>
#include <boost/asio/io_context.hpp>

#include "drivers/tilt/modbus_tilt_table.h"
#include "tests/drivers/helpers/cellsim_process.h"
#include "tests/drivers/helpers/hil.h"
#include "tests/drivers/helpers/modbus_hil.h"

namespace flexcast::drivers {
namespace {

using namespace std::chrono_literals;
using testing::CsvRow;
using testing::read_csv;
using testing::run_until;

class DriversModbusTiltTableHil : public testing::ModbusDeviceHilTest {
 protected:
  /// A tilt table at cellsim's tilt unit, polled every `poll_interval_s` (s).
  ModbusTiltTableOptions tilt_options(double poll_interval_s) const {
    ModbusTiltTableOptions options;
    options.slave_id = sim_.tilt_unit;
    options.poll_interval_s = poll_interval_s;
    return options;
  }
};

TEST_F(DriversModbusTiltTableHil, TiltHomesMovesRocksAndStops) {
  start_sim({"--time-scale", "10", "--faults", "tilt.drop_response=0.05", "--seed", "5"});
  ModbusTiltTable tilt(io_, start_bus(sim_.tilt_port), tilt_options(0.05));
  ASSERT_FALSE(activate(tilt));
  EXPECT_EQ(wait([&](CompletionHandler h) { tilt.move_to(10, h); }),
            make_error_code(DriverError::kRejected));
  EXPECT_FALSE(wait([&](CompletionHandler h) { tilt.home(h); }));
  EXPECT_TRUE(tilt.read().homed);
  EXPECT_FALSE(wait([&](CompletionHandler h) { tilt.move_to(12.5, h); }));
  EXPECT_NEAR(tilt.read().angle_deg, 12.5, 0.01);
  EXPECT_FALSE(wait([&](CompletionHandler h) { tilt.rock({5, 1.0, 4}, h); }));
  EXPECT_EQ(tilt.read().rock_cycles_done, 4);
  EXPECT_FALSE(wait([&](CompletionHandler h) { tilt.move_to(-20, h); }));
  EXPECT_NEAR(tilt.read().angle_deg, -20, 0.01);
  EXPECT_EQ(wait([&](CompletionHandler h) { tilt.move_to(60, h); }),
            make_error_code(DriverError::kBadArgument));
  // A stop in the middle of a long rock ends it early.
  std::error_code rock_result = make_error_code(DriverError::kBusy);
  tilt.rock({5, 2.0, 100}, [&](std::error_code ec) { rock_result = ec; });
  testing::run_for(io_, 300ms);
  EXPECT_FALSE(wait([&](CompletionHandler h) { tilt.stop(h); }));
  ASSERT_TRUE(run_until(
      io_, [&] { return rock_result != make_error_code(DriverError::kBusy); }, 3s));
  EXPECT_EQ(rock_result, make_error_code(DriverError::kAborted));
  // Each motion was executed once, whatever replies were lost.
  const auto rows = read_csv(sim_, "tilt_moves.csv");
  std::vector<std::string> kinds;
  for (const CsvRow& row : rows) kinds.push_back(row.cells.at(1));
  EXPECT_EQ(kinds, (std::vector<std::string>{"home", "move", "rock", "move", "rock"}));
}

TEST_F(DriversModbusTiltTableHil, AnAcknowledgedTiltEstopIsInTheStateItsCompletionSees) {
  start_sim({"--time-scale", "10"});
  // Slow polls: the state must not wait for one.
  ModbusTiltTable tilt(io_, start_bus(sim_.tilt_port), tilt_options(1.0));
  ASSERT_FALSE(activate(tilt));
  ASSERT_FALSE(wait([&](CompletionHandler h) { tilt.home(h); }));
  TiltStatus seen;
  ASSERT_FALSE(wait([&](CompletionHandler h) {
    tilt.emergency_stop([&, h](std::error_code ec) {
      seen = tilt.read();
      h(ec);
    });
  }));
  EXPECT_EQ(seen.state, TiltState::kEstopped);  // a reset acting on it clears the latch
  EXPECT_FALSE(seen.homed);
}

TEST_F(DriversModbusTiltTableHil, TiltDriveFaultIsAnEventAndClearNeedsAHome) {
  start_sim({"--time-scale", "10", "--faults", "tilt.fault_at_move=2"});
  ModbusTiltTable tilt(io_, start_bus(sim_.tilt_port), tilt_options(0.05));
  ASSERT_FALSE(activate(tilt));
  ASSERT_FALSE(wait([&](CompletionHandler h) { tilt.home(h); }));
  ASSERT_FALSE(wait([&](CompletionHandler h) { tilt.move_to(10, h); }));
  // The fault ends the move as an alarm (a fault noticed only by a timeout would be kTimeout).
  EXPECT_EQ(wait([&](CompletionHandler h) { tilt.move_to(-30, h); }),
            make_error_code(DriverError::kDeviceAlarm));
  EXPECT_TRUE(run_until(
      io_, [&] { return saw(EventKind::kFault); }, 1s));  // events are posted
  EXPECT_EQ(tilt.read().state, TiltState::kFault);
  EXPECT_EQ(wait([&](CompletionHandler h) { tilt.move_to(0, h); }),
            make_error_code(DriverError::kRejected));
  EXPECT_FALSE(wait([&](CompletionHandler h) { tilt.clear(h); }));
  EXPECT_FALSE(tilt.read().homed);
  EXPECT_FALSE(wait([&](CompletionHandler h) { tilt.home(h); }));
  EXPECT_FALSE(wait([&](CompletionHandler h) { tilt.move_to(5, h); }));
  const auto rows = read_csv(sim_, "tilt_moves.csv");
  ASSERT_EQ(rows.size(), 5u);
  EXPECT_EQ(std::count_if(rows.begin(), rows.end(),
                          [](const CsvRow& r) { return r.cells.at(6) != "done"; }),
            1);
}

}  // namespace
}  // namespace flexcast::drivers
