// --faults parsing: every key, combined; typos and bad values are errors.
#include "sim/fault_spec.h"

#include <gtest/gtest.h>

#include <string>

namespace flexcast::sim {
namespace {

TEST(SimFaultSpec, ParsesTheIssueExampleWithEveryKey) {
  const FaultParseResult r = parse_fault_spec(
      "printer.corrupt=0.01,printer.drop_ok=0.005,printer.reset_at_line=500,"
      "printer.thermal_runaway_at_s=60,dispenser.drop_response=0.05,dispenser.stall_at_shot=17,"
      "dispenser.reservoir_a_ml=300,dispenser.reservoir_b_ml=250,dispenser.ratio_error_at_shot=2,"
      "tilt.fault_at_move=3,tilt.drop_response=0.1,printer.corrupt_reply=0.2");
  ASSERT_EQ(r.error, "");
  EXPECT_DOUBLE_EQ(r.faults.printer.corrupt_probability, 0.01);
  EXPECT_DOUBLE_EQ(r.faults.printer.drop_ok_probability, 0.005);
  EXPECT_EQ(r.faults.printer.reset_at_line, 500);
  EXPECT_DOUBLE_EQ(r.faults.printer.thermal_runaway_at_s, 60);
  EXPECT_DOUBLE_EQ(r.faults.dispenser.drop_response_probability, 0.05);
  EXPECT_EQ(r.faults.dispenser.stall_at_shot, 17);
  EXPECT_EQ(r.faults.dispenser.ratio_error_at_shot, 2);
  EXPECT_DOUBLE_EQ(r.faults.dispenser.reservoir_a_ml, 300);
  EXPECT_DOUBLE_EQ(r.faults.dispenser.reservoir_b_ml, 250);
  EXPECT_EQ(r.faults.tilt.fault_at_move, 3);
  EXPECT_DOUBLE_EQ(r.faults.tilt.drop_response_probability, 0.1);
  EXPECT_DOUBLE_EQ(r.faults.printer.corrupt_reply_probability, 0.2);
}

TEST(SimFaultSpec, RejectsTyposAndBadValues) {
  EXPECT_NE(parse_fault_spec("printer.corupt=0.1").error.find("unknown fault key"),
            std::string::npos);
  EXPECT_NE(parse_fault_spec("printer.corrupt=2").error, "");
  EXPECT_NE(parse_fault_spec("printer.corrupt").error, "");
  EXPECT_NE(parse_fault_spec("dispenser.stall_at_shot=0").error, "");
  EXPECT_NE(parse_fault_spec("dispenser.stall_at_shot=1.5").error, "");
  EXPECT_NE(parse_fault_spec("tilt.fault_at_move=x").error, "");
  EXPECT_EQ(parse_fault_spec("").error, "");
}

TEST(SimFaultSpec, DeviceSeedsDifferPerDeviceAndPerSeed) {
  // Each device has its own stream, and --seed changes all of them.
  for (std::uint64_t seed = 0; seed < 100; ++seed) {
    EXPECT_NE(device_seed(seed, "printer"), device_seed(seed, "dispenser")) << seed;
    EXPECT_NE(device_seed(seed, "printer"), device_seed(seed, "tilt")) << seed;
    EXPECT_NE(device_seed(seed, "dispenser"), device_seed(seed, "tilt")) << seed;
    EXPECT_NE(device_seed(seed, "tilt"), device_seed(seed + 1, "tilt")) << seed;
  }
}

TEST(SimFaultSpec, DeviceSeedsRepeatAcrossRunsAndBuilds) {
  // sim/README.md: "runs repeat exactly". A recorded --seed 7 run must replay in another process
  // and another build, so the derivation is pinned (FNV-1a of the name, xor seed × 2^64/φ);
  // a hash of a pointer, std::hash or a time would pass an in-process comparison and fail here.
  EXPECT_EQ(device_seed(7, "printer"), 7188395004855335974ull);
  EXPECT_EQ(device_seed(7, "dispenser"), 10017056419734529393ull);
  EXPECT_EQ(device_seed(7, "tilt"), 6041956557347588679ull);
  EXPECT_EQ(device_seed(1, std::string("tilt")), 11415071244283318977ull);
}

}  // namespace
}  // namespace flexcast::sim
