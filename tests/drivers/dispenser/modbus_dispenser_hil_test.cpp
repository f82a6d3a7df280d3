// Hardware-in-the-loop tests of the dispenser driver running unattended, against the real cellsim
// over Modbus TCP: nothing cut short is a success, a timeout stops the pump, a used shot id and
// an empty reservoir have their own errors, warnings are not alarms, a watchdog trip found at
// activation is reported and cleared, refills, and a bounded bus queue.
#include <gtest/gtest.h>

#include <algorithm>
#include <boost/asio/io_context.hpp>
#include <memory>

#include "drivers/dispenser/modbus_dispenser.h"
#include "tests/drivers/helpers/cellsim_process.h"
#include "tests/drivers/helpers/dispenser_hil.h"
#include "tests/drivers/helpers/hil.h"

namespace flexcast::drivers {
namespace {

using namespace std::chrono_literals;
using testing::run_until;
using testing::ShotOutcome;

class DriversModbusDispenserHil : public testing::DispenserHilTest {
 protected:
  /// A bus to cellsim's dispenser: replies within 0.1 s, two retries.
  ModbusBusOptions bus_options() const {
    return testing::tcp_bus_options(sim_.dispenser_port, 0.1, 2);
  }
  /// A bus and an activated dispenser on it (replacing the ones before: a new host).
  void connect(ModbusDispenserOptions options) {
    dispenser_.reset();  // before the bus it uses
    bus_ = std::make_unique<ModbusBus>(io_, bus_options());
    bus_->start();
    dispenser_ = std::make_unique<ModbusDispenser>(io_, *bus_, options);
    ASSERT_FALSE(activate(*dispenser_));
  }
  /// connect() with the default dispenser options.
  void connect() { connect(dispenser_options()); }
  /// Starts shot `id` of `volume_ml` at `flow` mL/s.
  std::shared_ptr<ShotOutcome> start_shot(std::uint32_t id, double volume_ml, double flow = 10) {
    return DispenserHilTest::start_shot(
        *dispenser_, {.shot_id = id, .volume_ml = volume_ml, .flow_ml_per_s = flow});
  }
  /// Pours shot `id` of `volume_ml` at `flow` mL/s and waits for its completion.
  ShotOutcome shot(std::uint32_t id, double volume_ml, double flow = 10) {
    return pour(*dispenser_, {.shot_id = id, .volume_ml = volume_ml, .flow_ml_per_s = flow});
  }

  std::unique_ptr<ModbusBus> bus_;
  std::unique_ptr<ModbusDispenser> dispenser_;
};

TEST_F(DriversModbusDispenserHil, AShotEndedByStopIsAShortShotCarryingTheVolume) {
  start_sim({"--time-scale", "10"});
  connect();
  auto outcome = start_shot(1, 100, 10);  // 10 device s = 1 wall s
  ASSERT_TRUE(run_until(
      io_, [&] { return dispenser_->read().shot_dispensed_ml > 10; }, 5s));
  ASSERT_FALSE(wait([&](CompletionHandler h) { dispenser_->stop(h); }));
  ASSERT_TRUE(run_until(
      io_, [&] { return outcome->done; }, 5s));
  EXPECT_EQ(outcome->ec, make_error_code(DriverError::kShortShot));
  EXPECT_GT(outcome->result.dispensed_ml, 10);
  EXPECT_LT(outcome->result.dispensed_ml, 99);
  EXPECT_DOUBLE_EQ(outcome->result.requested_ml, 100);
  EXPECT_NE(outcome->result.message.find("of 100.0 ml"), std::string::npos)
      << outcome->result.message;
  EXPECT_EQ(shot_results(), std::vector<std::string>{"stopped"});
}

// dispenser.ratio_error_at_shot (sim/README.md): that shot delivers 10 % too little B. Through
// the real driver the shot is an alarm naming the ratio deviation, not a success, and the
// shots before and after it (once cleared) are poured normally.
TEST_F(DriversModbusDispenserHil, ARatioErrorIsAnAlarmNamingTheRatioDeviation) {
  start_sim({"--time-scale", "10", "--faults", "dispenser.ratio_error_at_shot=2"});
  connect();
  EXPECT_FALSE(shot(1, 4, 10).ec);
  const ShotOutcome bad = shot(2, 4, 10);
  EXPECT_EQ(bad.ec, make_error_code(DriverError::kDeviceAlarm)) << bad.result.message;
  EXPECT_EQ(bad.result.alarms, std::vector<std::string>{"ratio deviation"}) << bad.result.message;
  EXPECT_LT(bad.result.dispensed_ml, 4.0);  // B ran short
  EXPECT_GT(bad.result.dispensed_ml, 3.0);
  ASSERT_FALSE(wait([&](CompletionHandler h) { dispenser_->clear_alarms(h); }));
  EXPECT_FALSE(shot(3, 4, 10).ec);
  EXPECT_EQ(shot_results(), (std::vector<std::string>{"done", "ratio", "done"}));
}

TEST_F(DriversModbusDispenserHil, AShotThatTimesOutIsStoppedOnTheDevice) {
  // Device time runs at a twentieth of wall time: the shot cannot end within the driver's limit.
  start_sim({"--time-scale", "0.05"});
  ModbusDispenserOptions options = dispenser_options();
  options.prime_time_s = 0.2;
  options.shot_time_margin_s = 0.3;
  connect(options);
  const ShotOutcome outcome = shot(1, 2, 10);
  EXPECT_EQ(outcome.ec, make_error_code(DriverError::kTimeout));
  EXPECT_EQ(outcome.result.device_state, DispenserState::kIdle);  // stopped, not pumping
  EXPECT_NE(outcome.result.message.find("stopped"), std::string::npos) << outcome.result.message;
  ASSERT_TRUE(run_until(
      io_, [&] { return !shot_results().empty(); }, 2s))
      << "the pump was left running";
  EXPECT_EQ(shot_results(), std::vector<std::string>{"stopped"});
}

TEST_F(DriversModbusDispenserHil, AUsedShotIdHasItsOwnErrorNamingTheDevicesLastId) {
  start_sim({"--time-scale", "100"});
  connect();
  ASSERT_FALSE(shot(5, 2, 20).ec);
  const ShotOutcome used = shot(3, 2, 20);
  EXPECT_EQ(used.ec, make_error_code(DriverError::kShotIdUsed));
  EXPECT_EQ(used.result.device_last_shot_id, 5u);
  EXPECT_NE(used.result.message.find("last shot id is 5"), std::string::npos)
      << used.result.message;
  EXPECT_EQ(shot_results().size(), 1u);  // nothing poured for id 3
}

TEST_F(DriversModbusDispenserHil, LowReservoirIsAWarningAndAlarmClearedFiresWhileItStays) {
  // 200 mL of A is below the 5 % warning level; the first shot stalls (a real alarm).
  start_sim({"--time-scale", "100", "--faults",
             "dispenser.reservoir_a_ml=200,dispenser.stall_at_shot=1"});
  connect();
  ASSERT_TRUE(run_until(
      io_, [&] { return saw(EventKind::kWarning, "reservoir A low"); }, 2s));
  EXPECT_FALSE(saw(EventKind::kAlarm));
  EXPECT_TRUE(dispenser_->read().alarms.empty());
  EXPECT_EQ(dispenser_->read().warnings, std::vector<std::string>{"reservoir A low"});

  const ShotOutcome stalled = shot(1, 10, 20);
  EXPECT_EQ(stalled.ec, make_error_code(DriverError::kDeviceAlarm));
  EXPECT_NEAR(stalled.result.dispensed_ml, 5, 0.05);  // stalls half way, and says how much
  EXPECT_EQ(stalled.result.alarms, std::vector<std::string>{"motor stall"});
  ASSERT_FALSE(wait([&](CompletionHandler h) { dispenser_->clear_alarms(h); }));
  ASSERT_TRUE(run_until(
      io_, [&] { return saw(EventKind::kAlarmCleared); }, 2s))
      << "alarm-cleared must fire although the low-level warning stays";
  EXPECT_FALSE(dispenser_->read().warnings.empty());
}

TEST_F(DriversModbusDispenserHil, APurgeCutShortIsNotASuccess) {
  start_sim({"--time-scale", "10"});
  connect();
  bool done = false;
  std::error_code result;
  dispenser_->purge(50, [&](std::error_code ec) {  // 10 device s at the default 5 mL/s
    result = ec;
    done = true;
  });
  ASSERT_TRUE(run_until(
      io_, [&] { return dispenser_->read().state == DispenserState::kPurging; }, 3s));
  testing::run_for(io_, 200ms);
  ASSERT_FALSE(wait([&](CompletionHandler h) { dispenser_->stop(h); }));
  ASSERT_TRUE(run_until(
      io_, [&] { return done; }, 5s));
  EXPECT_EQ(result, make_error_code(DriverError::kShortShot));
  // A whole purge is proven by the totals and succeeds.
  EXPECT_FALSE(wait([&](CompletionHandler h) { dispenser_->prime(2, h); }));
}

TEST_F(DriversModbusDispenserHil, AWatchdogTripWhileTheHostWasGoneIsReportedAndClearedAtActivate) {
  start_sim({"--time-scale", "10"});
  ModbusDispenserOptions options = dispenser_options();
  options.watchdog_ms = 300;
  connect(options);
  auto outcome = start_shot(1, 200, 10);  // 20 device s = 2 wall s
  ASSERT_TRUE(run_until(
      io_, [&] { return dispenser_->read().shot_dispensed_ml > 5; }, 5s));
  // The host dies: no deactivate, no more polls.
  dispenser_.reset();
  bus_.reset();
  ASSERT_TRUE(run_until(
      io_, [&] { return !shot_results().empty(); }, 3s));
  ASSERT_EQ(shot_results(), std::vector<std::string>{"watchdog"});

  events_.clear();
  connect(options);  // a new host process
  const std::optional<ShotResult> cut = dispenser_->interrupted_shot();
  ASSERT_TRUE(cut.has_value());
  EXPECT_EQ(cut->shot_id, 1u);
  EXPECT_GT(cut->dispensed_ml, 5);
  EXPECT_LT(cut->dispensed_ml, 200);
  EXPECT_EQ(dispenser_->read().state, DispenserState::kIdle);  // cleared
  ASSERT_TRUE(run_until(
      io_, [&] { return saw(EventKind::kAlarm, "last shot 1 dispensed"); }, 2s));
  EXPECT_FALSE(shot(2, 2, 20).ec);  // and the pump works again
}

TEST_F(DriversModbusDispenserHil, DeactivateConfirmsTheWatchdogIsDisarmed) {
  start_sim({"--time-scale", "10"});
  ModbusDispenserOptions options = dispenser_options();
  options.watchdog_ms = 300;
  connect(options);
  EXPECT_FALSE(wait([&](CompletionHandler h) { dispenser_->deactivate(h); }));
  // Without a host for well over the watchdog time the pump stays out of alarm.
  testing::run_for(io_, 800ms);
  std::vector<std::uint16_t> words;
  std::error_code read = make_error_code(DriverError::kBusy);
  bus_->read(sim_.dispenser_unit, 2, 2, [&](std::error_code ec, std::vector<std::uint16_t> w) {
    read = ec;
    words = w;
  });
  ASSERT_TRUE(run_until(
      io_, [&] { return read != make_error_code(DriverError::kBusy); }, 2s));
  ASSERT_FALSE(read);
  EXPECT_EQ(words[0], 0);  // idle
  EXPECT_EQ(words[1], 0);  // no watchdog alarm

  connect(options);
  bus_->stop();  // the line is gone: the disarm cannot be confirmed, and that is reported
  EXPECT_EQ(wait([&](CompletionHandler h) { dispenser_->deactivate(h); }),
            make_error_code(DriverError::kNotConnected));
  ASSERT_TRUE(run_until(
      io_, [&] { return saw(EventKind::kAlarm, "could not be disarmed"); }, 1s));
}

TEST_F(DriversModbusDispenserHil, AShotThatWouldRunDryIsRefusedBeforeItStartsThenRefillHelps) {
  start_sim({"--time-scale", "100", "--faults", "dispenser.reservoir_a_ml=20"});
  connect();
  EXPECT_DOUBLE_EQ(dispenser_->read().reservoir_capacity_ml, 5000);
  const ShotOutcome dry = shot(1, 50, 20);  // needs 25 mL of A
  EXPECT_EQ(dry.ec, make_error_code(DriverError::kNotEnoughResin));
  EXPECT_NE(dry.result.message.find("part A: 20.0 ml in the reservoir"), std::string::npos)
      << dry.result.message;
  EXPECT_NE(dry.result.message.find("needs 25.0 ml"), std::string::npos) << dry.result.message;
  EXPECT_TRUE(shot_results().empty());  // refused before it started

  ASSERT_FALSE(wait([&](CompletionHandler h) { dispenser_->refill(ResinPart::kA, 100, h); }));
  EXPECT_NEAR(dispenser_->read().reservoir_a_ml, 120, 0.01);
  EXPECT_EQ(wait([&](CompletionHandler h) { dispenser_->refill(ResinPart::kB, 1, h); }),
            make_error_code(DriverError::kBadArgument));  // B is full: it would overflow
  EXPECT_NEAR(dispenser_->read().reservoir_b_ml, 5000, 0.01);
  const ShotOutcome poured = shot(1, 50, 20);
  EXPECT_FALSE(poured.ec) << poured.result.message;
  EXPECT_NEAR(dispenser_->read().reservoir_a_ml, 95, 0.01);
}

TEST_F(DriversModbusDispenserHil, AFullBusQueueRefusesRequestsButNeverAStop) {
  start_sim({"--time-scale", "100"});
  ModbusBusOptions options = bus_options();
  options.max_queued_requests = 8;
  ModbusBus bus(io_, options);
  bus.start();
  int ok = 0, full = 0, other = 0;
  for (int i = 0; i < 50; ++i) {
    bus.read(sim_.dispenser_unit, 0, 4, [&](std::error_code ec, std::vector<std::uint16_t>) {
      ++(ec == make_error_code(DriverError::kQueueFull) ? full : ec ? other : ok);
    });
  }
  std::error_code stop = make_error_code(DriverError::kBusy);
  bus.write(sim_.dispenser_unit, 43, {0x0F0F}, [&](std::error_code ec) { stop = ec; },
            {.retry = true, .urgent = true});
  ASSERT_TRUE(run_until(
      io_, [&] { return ok + full + other == 50 && stop != make_error_code(DriverError::kBusy); },
      5s));
  EXPECT_GT(full, 0);
  EXPECT_GE(ok, 8);
  EXPECT_EQ(other, 0);
  EXPECT_FALSE(stop);
  EXPECT_EQ(bus.stats().refused_full, static_cast<std::uint64_t>(full));
}

}  // namespace
}  // namespace flexcast::drivers
