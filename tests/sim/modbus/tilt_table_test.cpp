// The simulated tilt table through its register table: homing, limited moves, rocking,
// e-stop, exceptions, and every tilt fault key.
#include "sim/modbus/tilt_table.h"

#include <gtest/gtest.h>

#include <set>
#include <vector>

namespace flexcast::sim {
namespace {

namespace t = modbus::tilt;
using modbus::ExceptionCode;

SimTime at(double s) {
  return SimTime::at_seconds(s, s);
}

ExceptionCode write(TiltTable& dev, std::uint16_t address, std::int64_t value, double time) {
  const auto word = static_cast<std::uint16_t>(value);
  return dev.write_registers(address, std::span<const std::uint16_t>(&word, 1), at(time));
}

std::int64_t read(TiltTable& dev, std::uint16_t address, double time) {
  const modbus::RegisterSpec* spec = modbus::find_register(dev.table(), address);
  std::uint16_t words[2] = {0, 0};
  EXPECT_EQ(dev.read_registers(address, static_cast<std::uint16_t>(modbus::word_count(spec->type)),
                               words, at(time)),
            ExceptionCode::kNone);
  return modbus::decode(spec->type, words);
}

/// Homes the table at t = 0 and, homed at t = 2 s, starts a rocking program; the command's reply.
ExceptionCode home_then_rock(TiltTable& dev, std::int64_t amplitude_cdeg, std::int64_t period_ms,
                             std::int64_t cycles) {
  write(dev, t::kCommand, t::kCommandHome, 0);
  dev.advance(at(2));
  write(dev, t::kRockAmplitudeCdeg, amplitude_cdeg, 2);
  write(dev, t::kRockPeriodMs, period_ms, 2);
  write(dev, t::kRockCycles, cycles, 2);
  return write(dev, t::kCommand, t::kCommandRock, 2);
}

struct Fixture {
  std::vector<TiltMoveRecord> moves;
  TiltTable make(TiltFaults faults = {}) {
    TiltOptions options;
    options.faults = faults;
    options.on_move = [this](const TiltMoveRecord& r) { moves.push_back(r); };
    return TiltTable(options);
  }
};

TEST(SimTiltTable, MovesNeedHomingAndRespectSpeedAndAcceleration) {
  Fixture f;
  TiltTable dev = f.make();
  write(dev, t::kTargetCdeg, 2000, 0);
  EXPECT_EQ(write(dev, t::kCommand, t::kCommandMove, 0), ExceptionCode::kServerDeviceFailure);
  ASSERT_EQ(write(dev, t::kCommand, t::kCommandHome, 0), ExceptionCode::kNone);
  dev.advance(at(2));
  EXPECT_TRUE(read(dev, t::kFlags, 2) & t::kFlagHomed);
  // 20° at 30°/s with 90°/s²: ramp 1/3 s each side, cruise 1/3 s → 1 s.
  ASSERT_EQ(write(dev, t::kCommand, t::kCommandMove, 2), ExceptionCode::kNone);
  EXPECT_EQ(read(dev, t::kState, 2.5), static_cast<int>(t::State::kMoving));
  EXPECT_EQ(read(dev, t::kAngleCdeg, 2.5), 1000);  // half way at half time (symmetric profile)
  EXPECT_EQ(read(dev, t::kVelocityCdegPerS, 2.5), 3000);
  EXPECT_EQ(write(dev, t::kCommand, t::kCommandMove, 2.5), ExceptionCode::kServerDeviceBusy);
  dev.advance(at(3.01));
  EXPECT_EQ(read(dev, t::kAngleCdeg, 3.01), 2000);
  EXPECT_EQ(read(dev, t::kState, 3.01), static_cast<int>(t::State::kIdle));
  ASSERT_EQ(f.moves.size(), 2u);
  EXPECT_EQ(f.moves[1].kind, "move");
  EXPECT_NEAR(f.moves[1].end_s - f.moves[1].start_s, 1.0, 1e-9);
  EXPECT_EQ(read(dev, t::kMoveCounter, 3.01), 2);
}

TEST(SimTiltTable, RocksSinusoidallyForTheGivenCycles) {
  Fixture f;
  TiltTable dev = f.make();
  ASSERT_EQ(home_then_rock(dev, 500, 2000, 3), ExceptionCode::kNone);
  EXPECT_EQ(read(dev, t::kAngleCdeg, 2.5), 500);  // quarter period: +amplitude
  EXPECT_EQ(read(dev, t::kAngleCdeg, 3.5), -500);
  dev.advance(at(8.1));
  EXPECT_EQ(read(dev, t::kRockCyclesDone, 8.1), 3);
  EXPECT_EQ(read(dev, t::kState, 8.1), static_cast<int>(t::State::kIdle));
  // Too fast for the speed limit: 2π·20°/0.5 s > 30°/s.
  write(dev, t::kRockAmplitudeCdeg, 2000, 9);
  write(dev, t::kRockPeriodMs, 500, 9);
  EXPECT_EQ(write(dev, t::kCommand, t::kCommandRock, 9), ExceptionCode::kIllegalDataValue);
}

TEST(SimTiltTable, ARockEndingExactlyOnTimeCountsItsLastCycle) {
  // 2 s + 3 × 0.7 s: in floating point (4.1 − 2) / 0.7 is 2.999…, which once lost the last cycle.
  Fixture f;
  TiltTable dev = f.make();
  ASSERT_EQ(home_then_rock(dev, 200, 700, 3), ExceptionCode::kNone);
  const double end_s = 2 + 0.7 * 3;
  dev.advance(at(end_s));
  EXPECT_EQ(read(dev, t::kState, end_s), static_cast<int>(t::State::kIdle));
  EXPECT_EQ(read(dev, t::kRockCyclesDone, end_s), 3);
}

// A batch daemon runs for days: at a device time of 1e7 s or more, (t − start) / period in
// floating point is off by more than any fixed allowance, and a cycle is lost or gained.
// Every rock, started at any device time, counts k cycles exactly at start + k periods and
// k − 1 one tick before, and ends at its last cycle, never one early.
TEST(SimTiltTable, CycleCountIsExactAtAnyDeviceTime) {
  for (const double start_s : {2.0, 1e5, 1e7, 1e8}) {
    // 0.2 s, not the 0.1 s: rock_period_ms starts at 200 in the register map.
    for (const std::int64_t period_ms : {200, 700, 4000}) {
      for (const std::int64_t cycles : {1, 3, 100}) {
        SCOPED_TRACE(::testing::Message() << "start " << start_s << " s, period " << period_ms
                                          << " ms, " << cycles << " cycles");
        Fixture f;
        TiltTable dev = f.make();
        // Homing takes 1 s from 0°; the rock starts at start_s (as a host would send it).
        write(dev, t::kCommand, t::kCommandHome, start_s - 2);
        dev.advance(at(start_s - 0.5));
        ASSERT_TRUE(read(dev, t::kFlags, start_s - 0.5) & t::kFlagHomed);
        ASSERT_EQ(write(dev, t::kRockAmplitudeCdeg, 40, start_s), ExceptionCode::kNone);  // 0.4°
        ASSERT_EQ(write(dev, t::kRockPeriodMs, period_ms, start_s), ExceptionCode::kNone);
        ASSERT_EQ(write(dev, t::kRockCycles, cycles, start_s), ExceptionCode::kNone);
        ASSERT_EQ(write(dev, t::kCommand, t::kCommandRock, start_s), ExceptionCode::kNone);
        const double period_s = period_ms / 1000.0;
        for (const std::int64_t k :
             std::set<std::int64_t>{1, std::max<std::int64_t>(1, cycles / 2), cycles}) {
          const double boundary = start_s + period_s * static_cast<double>(k);
          const double before = boundary - kSimTickS;
          dev.advance(at(before));
          EXPECT_EQ(read(dev, t::kRockCyclesDone, before), k - 1) << "one tick before cycle " << k;
          EXPECT_EQ(read(dev, t::kState, before), static_cast<int>(t::State::kRocking));
          dev.advance(at(boundary));
          EXPECT_EQ(read(dev, t::kRockCyclesDone, boundary), k) << "at cycle " << k;
        }
        const double end_s = start_s + period_s * static_cast<double>(cycles);
        EXPECT_EQ(read(dev, t::kState, end_s), static_cast<int>(t::State::kIdle));
        ASSERT_FALSE(f.moves.empty());
        EXPECT_EQ(f.moves.back().kind, "rock");
        EXPECT_EQ(f.moves.back().result, "done");
        EXPECT_NEAR(f.moves.back().end_s - f.moves.back().start_s, period_s * cycles, 1e-6);
        EXPECT_NEAR(f.moves.back().to_deg, 0.0, 1e-9) << "a whole number of cycles ends at 0°";
      }
    }
  }
}

TEST(SimTiltTable, EstopLatchesUntilClearedAndHomedAgain) {
  Fixture f;
  TiltTable dev = f.make();
  write(dev, t::kCommand, t::kCommandHome, 0);
  dev.advance(at(2));
  write(dev, t::kTargetCdeg, -3000, 2);
  write(dev, t::kCommand, t::kCommandMove, 2);
  write(dev, t::kCommand, t::kCommandEstop, 2.3);
  EXPECT_EQ(read(dev, t::kState, 2.4), static_cast<int>(t::State::kEstopped));
  EXPECT_EQ(write(dev, t::kCommand, t::kCommandMove, 2.4), ExceptionCode::kServerDeviceFailure);
  EXPECT_EQ(write(dev, t::kCommand, t::kCommandClear, 2.5), ExceptionCode::kNone);
  EXPECT_FALSE(read(dev, t::kFlags, 2.5) & t::kFlagHomed);
  EXPECT_EQ(f.moves.back().result, "estop");
}

TEST(SimTiltTable, FaultAtMoveTripsADriveFault) {
  Fixture f;
  TiltFaults faults;
  faults.fault_at_move = 2;
  TiltTable dev = f.make(faults);
  write(dev, t::kCommand, t::kCommandHome, 0);
  dev.advance(at(2));
  write(dev, t::kTargetCdeg, 1000, 2);
  write(dev, t::kCommand, t::kCommandMove, 2);
  dev.advance(at(4));
  write(dev, t::kTargetCdeg, 3000, 4);
  write(dev, t::kCommand, t::kCommandMove, 4);
  dev.advance(at(6));
  EXPECT_EQ(read(dev, t::kState, 6), static_cast<int>(t::State::kFault));
  EXPECT_EQ(read(dev, t::kFaultCode, 6), static_cast<int>(t::FaultCode::kDriveFault));
  ASSERT_EQ(f.moves.size(), 3u);
  EXPECT_EQ(f.moves[1].result, "done");
  EXPECT_EQ(f.moves[2].result, "fault");
  EXPECT_NEAR(f.moves[2].to_deg, 20.0, 0.01);  // stopped half way between 10° and 30°
}

TEST(SimTiltTable, FaultDropResponseIsSeeded) {
  TiltOptions options;
  options.faults.drop_response_probability = 0.5;
  options.seed = 4;
  TiltTable a(options), b(options);
  int same = 0, dropped = 0;
  for (int i = 0; i < 200; ++i) {
    const bool da = a.drop_response();
    same += da == b.drop_response();
    dropped += da;
  }
  EXPECT_EQ(same, 200);
  EXPECT_GT(dropped, 70);
  EXPECT_LT(dropped, 130);
}

}  // namespace
}  // namespace flexcast::sim
