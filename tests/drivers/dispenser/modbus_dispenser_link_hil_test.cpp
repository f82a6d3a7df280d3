// Hardware-in-the-loop tests of the dispenser driver against the real cellsim binary over
// Modbus TCP: exactly-once shots under lost replies, alarms, wrong devices, link cuts, restarts
// and the communication watchdog.
#include <gtest/gtest.h>

#include <algorithm>
#include <boost/asio/io_context.hpp>
#include <map>

#include "drivers/dispenser/modbus_dispenser.h"
#include "firmware_protocols/modbus/dispenser_registers.h"
#include "tests/drivers/helpers/cellsim_process.h"
#include "tests/drivers/helpers/dispenser_hil.h"
#include "tests/drivers/helpers/hil.h"
#include "tests/drivers/helpers/modbus_hil.h"

namespace flexcast::drivers {
namespace {

using namespace std::chrono_literals;
using testing::CellsimProcess;
using testing::CsvRow;
using testing::read_csv;
using testing::run_until;
using testing::ShotOutcome;

class DriversModbusDispenserLinkHil : public testing::DispenserHilTest {
 protected:
  /// The simulator's shot log holds shots 1..`shots`, each once and done, pouring `commanded_ml`.
  void expect_each_shot_poured_once(std::size_t shots, double commanded_ml) {
    std::map<std::uint32_t, int> count;
    double dispensed_ul = 0;
    for (const CsvRow& row : read_csv(sim_, "dispenser_shots.csv")) {
      ++count[static_cast<std::uint32_t>(row.number(0))];
      dispensed_ul += row.number(1) + row.number(2);
      EXPECT_EQ(row.cells.at(5), "done");
    }
    ASSERT_EQ(count.size(), shots);
    for (const auto& [id, n] : count) EXPECT_EQ(n, 1) << "shot id " << id;
    EXPECT_NEAR(dispensed_ul / 1000.0, commanded_ml, commanded_ml * 0.001);
  }
};

TEST_F(DriversModbusDispenserLinkHil, TwoHundredShotsWithLostRepliesArePouredExactlyOnce) {
  start_sim({"--time-scale", "100", "--faults", "dispenser.drop_response=0.05", "--seed", "11"});
  ModbusDispenser dispenser(io_, start_bus(sim_.dispenser_port), dispenser_options());
  ASSERT_FALSE(activate(dispenser));

  double commanded_ml = 0;
  int readbacks = 0, restarts = 0;
  for (std::uint32_t id = 1; id <= 200; ++id) {
    // 30 mL/s: 8 bar at the mix head (above 10 bar trips overpressure).
    const ShotRequest shot{.shot_id = id, .volume_ml = 1.0 + (id % 7) * 0.5, .flow_ml_per_s = 30};
    commanded_ml += shot.volume_ml;
    const ShotOutcome poured = pour(dispenser, shot, 10s);
    ASSERT_TRUE(poured.done) << "shot " << id;
    ASSERT_FALSE(poured.ec) << "shot " << id << ": " << poured.ec.message();
    EXPECT_NEAR(poured.result.dispensed_ml, shot.volume_ml, 0.002) << "shot " << id;
    readbacks += poured.result.readbacks;
    restarts += poured.result.start_attempts - 1;
  }
  // Lost replies to START really happened and were resolved by reading back.
  EXPECT_GT(readbacks, 0);
  RecordProperty("readbacks", readbacks);
  RecordProperty("restarts", restarts);

  ASSERT_NO_FATAL_FAILURE(expect_each_shot_poured_once(200, commanded_ml));

  // The device's own counters agree.
  DispenserStatus status;
  ASSERT_NO_FATAL_FAILURE(refresh(dispenser, status));
  EXPECT_EQ(status.last_shot_id, 200u);
  EXPECT_EQ(status.shot_counter, 200u);
  EXPECT_NEAR(status.total_a_ml + status.total_b_ml, commanded_ml, commanded_ml * 0.001);

  // Repeating an executed id pours nothing.
  const ShotOutcome repeat = pour(dispenser, {.shot_id = 200, .volume_ml = 2}, 2s);
  ASSERT_TRUE(repeat.done);
  EXPECT_FALSE(repeat.ec);
  EXPECT_TRUE(repeat.result.already_executed);
  EXPECT_EQ(repeat.result.start_attempts, 0);
  EXPECT_EQ(read_csv(sim_, "dispenser_shots.csv").size(), 200u);
}

TEST_F(DriversModbusDispenserLinkHil, StalledShotRaisesAnAlarmAndIsNotRepeated) {
  start_sim({"--time-scale", "20", "--faults", "dispenser.stall_at_shot=2"});
  ModbusDispenser dispenser(io_, start_bus(sim_.dispenser_port), dispenser_options());
  ASSERT_FALSE(activate(dispenser));
  auto twenty_ml = [](std::uint32_t id) {
    return ShotRequest{.shot_id = id, .volume_ml = 20, .flow_ml_per_s = 20};
  };
  EXPECT_FALSE(pour(dispenser, twenty_ml(1), 10s).ec);
  const auto before = std::chrono::steady_clock::now();
  const ShotOutcome stalled = pour(dispenser, twenty_ml(2), 10s);
  EXPECT_EQ(stalled.ec, make_error_code(DriverError::kDeviceAlarm));
  // 0.5 s priming + half of a 1 s shot at time scale 20, then one poll: well under a second.
  EXPECT_LT(std::chrono::steady_clock::now() - before, 1s);
  EXPECT_TRUE(run_until(
      io_, [&] { return saw(EventKind::kAlarm, "motor stall"); }, 1s));  // events are posted
  EXPECT_NEAR(stalled.result.dispensed_ml, 10, 0.5);
  EXPECT_EQ(dispenser.read().state, DispenserState::kAlarm);
  // No new shot while the alarm is latched.
  EXPECT_EQ(pour(dispenser, twenty_ml(3), 10s).ec, make_error_code(DriverError::kDeviceAlarm));
  EXPECT_FALSE(wait([&](CompletionHandler h) { dispenser.clear_alarms(h); }));
  EXPECT_EQ(dispenser.read().state, DispenserState::kIdle);
  EXPECT_TRUE(run_until(
      io_, [&] { return saw(EventKind::kAlarmCleared); }, 1s));  // events are posted
  EXPECT_FALSE(pour(dispenser, twenty_ml(4), 10s).ec);
  const auto rows = read_csv(sim_, "dispenser_shots.csv");
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[1].cells[0], "2");
  EXPECT_EQ(rows[1].cells[5], "stall");
  EXPECT_EQ(rows[2].cells[0], "4");
}

TEST_F(DriversModbusDispenserLinkHil, PurgeAndPrimeRunToTheEnd) {
  start_sim({"--time-scale", "50"});
  ModbusDispenser dispenser(io_, start_bus(sim_.dispenser_port), dispenser_options());
  ASSERT_FALSE(activate(dispenser));
  const double before = dispenser.read().total_a_ml + dispenser.read().total_b_ml;
  EXPECT_FALSE(wait([&](CompletionHandler h) { dispenser.prime(5, h); }));
  EXPECT_FALSE(wait([&](CompletionHandler h) { dispenser.purge(10, h); }));
  DispenserStatus status;
  ASSERT_NO_FATAL_FAILURE(refresh(dispenser, status));
  EXPECT_NEAR(status.total_a_ml + status.total_b_ml - before, 15, 0.05);
  EXPECT_EQ(wait([&](CompletionHandler h) { dispenser.purge(-1, h); }),
            make_error_code(DriverError::kBadArgument));
}

TEST_F(DriversModbusDispenserLinkHil, WrongSlaveTypeAndDeadEndpointAreRefused) {
  start_sim({});
  ModbusDispenserOptions options;
  options.slave_id = sim_.tilt_unit;
  ModbusDispenser not_a_dispenser(io_, start_bus(sim_.tilt_port), options);
  EXPECT_EQ(activate(not_a_dispenser), make_error_code(DriverError::kWrongDevice));
  sim_.kill_now();
  ModbusDispenser nobody(io_, start_bus(sim_.dispenser_port), {});
  const std::error_code ec = activate(nobody);
  EXPECT_TRUE(ec == make_error_code(DriverError::kNotConnected) ||
              ec == make_error_code(DriverError::kLinkLost))
      << ec.message();
}

TEST_F(DriversModbusDispenserLinkHil, LinkCutIsReportedByTheKeepAlivePoll) {
  start_sim({});
  ModbusDispenser dispenser(io_, start_bus(sim_.dispenser_port), dispenser_options(0.1));
  ASSERT_FALSE(activate(dispenser));
  testing::run_for(io_, 300ms);
  EXPECT_FALSE(saw(EventKind::kLinkLost));
  sim_.kill_now();
  const auto killed = std::chrono::steady_clock::now();
  ASSERT_TRUE(run_until(
      io_, [&] { return saw(EventKind::kLinkLost); }, 3s));
  EXPECT_LT(std::chrono::steady_clock::now() - killed, 1s);
  EXPECT_EQ(dispenser.read().state, DispenserState::kOffline);
}

TEST_F(DriversModbusDispenserLinkHil, DispenserComesBackAfterTheSimulatorRestarts) {
  start_sim({});
  const int port = sim_.dispenser_port;
  ModbusBus& bus = start_bus(port);
  const ModbusDispenserOptions options = dispenser_options();
  ModbusDispenser dispenser(io_, bus, options);
  ASSERT_FALSE(activate(dispenser));
  sim_.kill_now();
  ASSERT_TRUE(run_until(
      io_, [&] { return saw(EventKind::kLinkLost); }, 3s));
  CellsimProcess again;
  ASSERT_TRUE(again.start({"--dispenser-port", std::to_string(port)})) << again.stderr_text();
  ASSERT_TRUE(run_until(
      io_, [&] { return saw(EventKind::kReconnected); }, 3s));
  EXPECT_EQ(dispenser.read().state, DispenserState::kIdle);
  EXPECT_GE(bus.stats().reconnects, 1u);
  // The restarted device got its watchdog armed again.
  std::vector<std::uint16_t> watchdog;
  testing::run_for(io_, 200ms);
  bus.read(sim_.dispenser_unit, modbus::dispenser::kWatchdogMs, 1,
           [&](std::error_code, std::vector<std::uint16_t> w) { watchdog = w; });
  ASSERT_TRUE(run_until(
      io_, [&] { return !watchdog.empty(); }, 2s));
  EXPECT_EQ(watchdog[0], options.watchdog_ms);
  const ShotOutcome poured = pour(dispenser, {.shot_id = 1, .volume_ml = 1}, 5s);
  ASSERT_TRUE(poured.done);
  EXPECT_FALSE(poured.ec) << poured.ec.message();
}

TEST_F(DriversModbusDispenserLinkHil, KeepAlivePollingFeedsTheWatchdog) {
  start_sim({"--time-scale", "10"});
  ModbusBus& bus = start_bus(sim_.dispenser_port);
  ModbusDispenserOptions options = dispenser_options(0.1);
  // The watchdog (wall time in cellsim) is ten poll periods long: a poll delayed by a loaded
  // machine for less than 0.9 s must not trip it (a 300 ms watchdog against a 100 ms poll did).
  options.watchdog_ms = 1000;
  ModbusDispenser dispenser(io_, bus, options);
  ASSERT_FALSE(activate(dispenser));
  testing::run_for(io_, 2500ms);  // 2.5 watchdog periods of polling
  EXPECT_FALSE(saw(EventKind::kAlarm)) << "watchdog tripped while polling";
  EXPECT_EQ(dispenser.read().state, DispenserState::kIdle);
  // Without polling (a host that hangs) the watchdog trips: proof that the poll is what feeds it.
  // Any request would feed it, so the silence cannot be watched; cellsim compares its own wall
  // clock with the last request, so a silence of twice the watchdog trips it on any load.
  dispenser.deactivate();  // disarms the watchdog; arm it again by hand, then stay silent
  bool armed = false;
  bus.write(sim_.dispenser_unit, modbus::dispenser::kWatchdogMs, {1000},
            [&](std::error_code ec) { armed = !ec; });
  ASSERT_TRUE(run_until(
      io_, [&] { return armed; }, 5s))
      << "the watchdog was not armed";
  testing::run_for(io_, 2000ms);
  ModbusDispenser probe(io_, bus, options);
  ASSERT_FALSE(activate(probe));
  EXPECT_TRUE(run_until(
      io_, [&] { return saw(EventKind::kAlarm, "watchdog"); }, 1s));  // events are posted
}

}  // namespace
}  // namespace flexcast::drivers
