// The simulated dispenser through its register table: shots, idempotent shot ids, exceptions,
// alarms, watchdog, non-volatile counters, and every dispenser fault key.
#include "sim/modbus/resin_dispenser.h"
#include "tests/helpers/scratch_dir.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <vector>

namespace flexcast::sim {
namespace {

namespace d = modbus::dispenser;
using modbus::ExceptionCode;

SimTime at(double s) {
  return SimTime::at_seconds(s, s);
}

ExceptionCode write32(ResinDispenser& dev, std::uint16_t address, std::int64_t value, double t) {
  std::uint16_t words[2];
  modbus::encode(modbus::RegisterType::kU32, value, words);
  return dev.write_registers(address, words, at(t));
}

ExceptionCode write16(ResinDispenser& dev, std::uint16_t address, std::uint16_t value, double t) {
  return dev.write_registers(address, std::span<const std::uint16_t>(&value, 1), at(t));
}

std::int64_t read(ResinDispenser& dev, std::uint16_t address, double t) {
  const modbus::RegisterSpec* spec = modbus::find_register(dev.table(), address);
  std::uint16_t words[2] = {0, 0};
  EXPECT_EQ(dev.read_registers(address, static_cast<std::uint16_t>(modbus::word_count(spec->type)),
                               words, at(t)),
            ExceptionCode::kNone);
  return modbus::decode(spec->type, words);
}

struct Fixture {
  std::vector<ShotRecord> shots;
  ResinDispenser make(DispenserFaults faults = {}) {
    DispenserOptions options;
    options.faults = faults;
    options.on_shot = [this](const ShotRecord& r) { shots.push_back(r); };
    return ResinDispenser(options);
  }
};

// 20 mL at 10 mL/s, ratio 1:1, shot `id`, started at t.
ExceptionCode start_shot(ResinDispenser& dev, std::int64_t id, double t) {
  EXPECT_EQ(write32(dev, d::kShotVolumeUl, 20000, t), ExceptionCode::kNone);
  EXPECT_EQ(write32(dev, d::kFlowRateUlPerS, 10000, t), ExceptionCode::kNone);
  EXPECT_EQ(write32(dev, d::kShotId, id, t), ExceptionCode::kNone);
  return write16(dev, d::kCommand, d::kCommandStartShot, t);
}

// start_shot(), then the device runs for 5 s: long enough for the whole shot.
void pour(ResinDispenser& dev, std::int64_t id, double t) {
  start_shot(dev, id, t);
  dev.advance(at(t + 5));
}

TEST(SimResinDispenser, ShotIsFlowLimitedAndDrainsTheReservoirs) {
  Fixture f;
  ResinDispenser dev = f.make();
  ASSERT_EQ(start_shot(dev, 1, 0), ExceptionCode::kNone);
  EXPECT_EQ(read(dev, d::kState, 0.1), static_cast<int>(d::State::kPriming));
  EXPECT_EQ(read(dev, d::kState, 1.0), static_cast<int>(d::State::kDosing));
  EXPECT_NEAR(read(dev, d::kShotDispensedUl, 1.5), 10000, 1);  // 1 s of dosing at 10 mL/s
  EXPECT_GT(read(dev, d::kPressureCbar, 1.5), 0);
  dev.advance(at(3.0));
  EXPECT_EQ(read(dev, d::kState, 3.0), static_cast<int>(d::State::kIdle));
  ASSERT_EQ(f.shots.size(), 1u);
  EXPECT_NEAR(f.shots[0].a_ul + f.shots[0].b_ul, 20000, 1);
  EXPECT_NEAR(f.shots[0].a_ul, 10000, 1);
  EXPECT_NEAR(f.shots[0].end_s, 2.5, 1e-9);  // 0.5 s priming + 2 s dosing
  EXPECT_EQ(read(dev, d::kLastShotId, 3), 1);
  EXPECT_EQ(read(dev, d::kShotCounter, 3), 1);
  EXPECT_NEAR(read(dev, d::kReservoirAUl, 3), 5000000 - 10000, 1);
  EXPECT_NEAR(read(dev, d::kTotalBUl, 3), 10000, 1);
}

TEST(SimResinDispenser, AShotIdIsExecutedAtMostOnce) {
  Fixture f;
  ResinDispenser dev = f.make();
  start_shot(dev, 7, 0);
  dev.advance(at(5));
  // A host retrying after a lost reply writes the same id and start again: nothing is poured.
  EXPECT_EQ(start_shot(dev, 7, 5), ExceptionCode::kNone);
  dev.advance(at(10));
  EXPECT_EQ(f.shots.size(), 1u);
  EXPECT_EQ(read(dev, d::kShotCounter, 10), 1);
  EXPECT_EQ(start_shot(dev, 8, 10), ExceptionCode::kNone);
  dev.advance(at(15));
  EXPECT_EQ(f.shots.size(), 2u);
}

TEST(SimResinDispenser, AnswersWithModbusExceptions) {
  Fixture f;
  ResinDispenser dev = f.make();
  std::uint16_t words[4];
  EXPECT_EQ(dev.read_registers(1000, 1, words, at(0)), ExceptionCode::kIllegalDataAddress);
  EXPECT_EQ(write16(dev, d::kState, 1, 0), ExceptionCode::kIllegalDataAddress);
  EXPECT_EQ(write32(dev, d::kShotVolumeUl, 1, 0), ExceptionCode::kIllegalDataValue);
  EXPECT_EQ(write16(dev, d::kCommand, 0x1234, 0), ExceptionCode::kIllegalDataValue);
  start_shot(dev, 1, 0);
  EXPECT_EQ(write16(dev, d::kCommand, d::kCommandStartShot, 0.2), ExceptionCode::kServerDeviceBusy);
}

TEST(SimResinDispenser, OverpressureStopsAtHighFlow) {
  Fixture f;
  ResinDispenser dev = f.make();
  write32(dev, d::kFlowRateUlPerS, 45000, 0);  // 0.5 + 0.25·45 = 11.75 bar
  write32(dev, d::kShotId, 1, 0);
  write16(dev, d::kCommand, d::kCommandStartShot, 0);
  dev.advance(at(1));
  EXPECT_EQ(read(dev, d::kState, 1), static_cast<int>(d::State::kAlarm));
  EXPECT_TRUE(read(dev, d::kAlarms, 1) & d::kAlarmOverpressure);
  EXPECT_EQ(write16(dev, d::kCommand, d::kCommandStartShot, 1),
            ExceptionCode::kServerDeviceFailure);
  EXPECT_EQ(write16(dev, d::kCommand, d::kCommandClearAlarm, 1), ExceptionCode::kNone);
  EXPECT_EQ(read(dev, d::kState, 1), static_cast<int>(d::State::kIdle));
}

TEST(SimResinDispenser, WatchdogStopsThePumpWithoutRequests) {
  Fixture f;
  ResinDispenser dev = f.make();
  write16(dev, d::kWatchdogMs, 500, 0);
  start_shot(dev, 1, 0);
  dev.advance(at(1.0));  // no request since t = 0
  EXPECT_EQ(read(dev, d::kState, 1.0), static_cast<int>(d::State::kAlarm));
  EXPECT_TRUE(read(dev, d::kAlarms, 1.0) & d::kAlarmWatchdog);
  ASSERT_EQ(f.shots.size(), 1u);
  EXPECT_EQ(f.shots[0].result, "watchdog");
  EXPECT_NEAR(f.shots[0].end_s, 0.5, 1e-9);
  EXPECT_EQ(f.shots[0].a_ul, 0);  // still priming
}

TEST(SimResinDispenser, PurgeDoesNotCountAsAShot) {
  Fixture f;
  ResinDispenser dev = f.make();
  write16(dev, d::kCommand, d::kCommandPurge, 0);
  EXPECT_EQ(read(dev, d::kState, 0.1), static_cast<int>(d::State::kPurging));
  dev.advance(at(5));
  EXPECT_TRUE(f.shots.empty());
  EXPECT_NEAR(read(dev, d::kTotalAUl, 5) + read(dev, d::kTotalBUl, 5), 5000, 2);
}

TEST(SimResinDispenser, CountersAreNonVolatile) {
  const testing::ScratchDir dir;
  const auto path = dir / "nv.json";
  {
    DispenserOptions options;
    options.nv_path = path.string();
    ResinDispenser dev(options);
    pour(dev, 41, 0);
  }
  DispenserOptions options;
  options.nv_path = path.string();
  ResinDispenser again(options);
  EXPECT_EQ(read(again, d::kLastShotId, 0), 41);
  EXPECT_EQ(read(again, d::kShotCounter, 0), 1);
  EXPECT_NEAR(read(again, d::kTotalAUl, 0), 10000, 1);
}

TEST(SimResinDispenser, FaultStallAtShot) {
  Fixture f;
  ResinDispenser dev = f.make({.stall_at_shot = 2});
  pour(dev, 1, 0);
  pour(dev, 2, 5);
  ASSERT_EQ(f.shots.size(), 2u);
  EXPECT_EQ(f.shots[0].result, "done");
  EXPECT_EQ(f.shots[1].result, "stall");
  EXPECT_NEAR(f.shots[1].a_ul + f.shots[1].b_ul, 10000, 1);
  EXPECT_TRUE(read(dev, d::kAlarms, 10) & d::kAlarmMotorStall);
  EXPECT_EQ(read(dev, d::kLastShotId, 10), 2);  // executed (partly): never retried
}

TEST(SimResinDispenser, FaultRatioErrorAtShot) {
  Fixture f;
  ResinDispenser dev = f.make({.ratio_error_at_shot = 1});
  pour(dev, 1, 0);
  ASSERT_EQ(f.shots.size(), 1u);
  EXPECT_NEAR(f.shots[0].b_ul, 0.9 * f.shots[0].a_ul, 1);
  EXPECT_TRUE(read(dev, d::kAlarms, 5) & d::kAlarmRatioDeviation);
}

TEST(SimResinDispenser, FaultReservoirSizeRunsDry) {
  Fixture f;
  ResinDispenser dev = f.make({.reservoir_a_ml = 5});  // less than the 10 mL of A a shot needs
  EXPECT_TRUE(read(dev, d::kAlarms, 0) & d::kAlarmReservoirALow);
  pour(dev, 1, 0);
  ASSERT_EQ(f.shots.size(), 1u);
  EXPECT_EQ(f.shots[0].result, "empty");
  EXPECT_NEAR(f.shots[0].a_ul, 5000, 1);
  EXPECT_TRUE(read(dev, d::kAlarms, 5) & d::kAlarmAirInLine);
  EXPECT_EQ(write16(dev, d::kCommand, d::kCommandClearAlarm, 5),
            ExceptionCode::kServerDeviceFailure);
}

TEST(SimResinDispenser, RefillAddsUpToTheCapacityAndLetsAnEmptyAlarmClear) {
  Fixture f;
  ResinDispenser dev = f.make({.reservoir_a_ml = 5});
  EXPECT_EQ(read(dev, d::kReservoirCapacityUl, 0), 5000000);
  pour(dev, 1, 0);
  ASSERT_EQ(read(dev, d::kState, 5), static_cast<int>(d::State::kAlarm));  // ran dry
  // Refilling A by more than fits is refused; what fits is added, in alarm too.
  ASSERT_EQ(write32(dev, d::kRefillVolumeUl, 5000001, 5), ExceptionCode::kNone);
  EXPECT_EQ(write16(dev, d::kCommand, d::kCommandRefillA, 5), ExceptionCode::kIllegalDataValue);
  EXPECT_EQ(read(dev, d::kReservoirAUl, 5), 0);
  ASSERT_EQ(write32(dev, d::kRefillVolumeUl, 3000000, 5), ExceptionCode::kNone);
  EXPECT_EQ(write16(dev, d::kCommand, d::kCommandRefillA, 5), ExceptionCode::kNone);
  EXPECT_EQ(read(dev, d::kReservoirAUl, 5), 3000000);
  EXPECT_EQ(read(dev, d::kReservoirBUl, 5), 5000000 - 5000);  // B untouched
  EXPECT_EQ(write16(dev, d::kCommand, d::kCommandClearAlarm, 5), ExceptionCode::kNone);
  EXPECT_EQ(read(dev, d::kState, 5), static_cast<int>(d::State::kIdle));
  // While pumping, a refill is refused as busy.
  ASSERT_EQ(start_shot(dev, 2, 6), ExceptionCode::kNone);
  EXPECT_EQ(write16(dev, d::kCommand, d::kCommandRefillB, 6.1), ExceptionCode::kServerDeviceBusy);
}

TEST(SimResinDispenser, FaultReservoirBSizeRunsDry) {
  Fixture f;
  ResinDispenser dev = f.make({.reservoir_b_ml = 2});
  EXPECT_FALSE(read(dev, d::kAlarms, 0) & d::kAlarmReservoirALow);
  EXPECT_TRUE(read(dev, d::kAlarms, 0) & d::kAlarmReservoirBLow);
  pour(dev, 1, 0);
  ASSERT_EQ(f.shots.size(), 1u);
  EXPECT_EQ(f.shots[0].result, "empty");
  EXPECT_NEAR(f.shots[0].b_ul, 2000, 1);
  EXPECT_NEAR(f.shots[0].a_ul, 2000, 1);  // both pumps stop together
}

TEST(SimResinDispenser, FaultDropResponseIsSeeded) {
  DispenserOptions options;
  options.faults.drop_response_probability = 0.25;
  options.seed = 9;
  auto count = [&] {
    ResinDispenser dev(options);
    int dropped = 0;
    for (int i = 0; i < 400; ++i) dropped += dev.drop_response();
    return dropped;
  };
  const int dropped = count();
  EXPECT_EQ(dropped, count());
  EXPECT_GT(dropped, 60);
  EXPECT_LT(dropped, 140);
}

}  // namespace
}  // namespace flexcast::sim
