// One clock for the drivers: device time scaled by cellsim's time_scale (read from its
// endpoints.json), carried by every status snapshot and job time, against the real cellsim.
#include "drivers/device_clock.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <boost/asio/io_context.hpp>
#include <filesystem>
#include <fstream>

#include "drivers/dispenser/modbus_dispenser.h"
#include "drivers/printer/marlin_host.h"
#include "tests/drivers/helpers/cellsim_process.h"
#include "tests/drivers/helpers/hil.h"
#include "tests/helpers/scratch_dir.h"

namespace flexcast::drivers {
namespace {

using namespace std::chrono_literals;
using testing::run_until;

double wall_s(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

TEST(DriversDeviceClock, RunsAtItsTimeScaleAndReadsCellsimsEndpoints) {
  // Each device reading is bracketed by two steady readings, so the bounds hold however long
  // the process is preempted between them (no timing tolerance on a loaded machine).
  const DeviceClock clock(10);
  const auto before0 = std::chrono::steady_clock::now();
  const auto device0 = clock.now();
  const auto after0 = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - after0 < 20ms) {
  }
  const auto before1 = std::chrono::steady_clock::now();
  const auto device1 = clock.now();
  const auto after1 = std::chrono::steady_clock::now();
  const double device_s = DeviceClock::seconds_between(device0, device1);
  EXPECT_GE(device_s, 10 * wall_s(after0, before1) - 1e-6);
  EXPECT_LE(device_s, 10 * wall_s(before0, after1) + 1e-6);
  EXPECT_DOUBLE_EQ(DeviceClock::steady().time_scale(), 1);

  const flexcast::testing::ScratchDir scratch;
  const std::filesystem::path& dir = scratch.path();
  std::ofstream(dir / "endpoints.json") << R"({"time_scale": 600, "seed": 1})";
  EXPECT_DOUBLE_EQ(read_time_scale((dir / "endpoints.json").string()).time_scale, 600);
  std::ofstream(dir / "old.json") << R"({"seed": 1})";
  const TimeScaleRead old = read_time_scale((dir / "old.json").string());
  EXPECT_TRUE(old.error.empty());
  EXPECT_DOUBLE_EQ(old.time_scale, 1);
  std::ofstream(dir / "bad.json") << R"({"time_scale": -2})";
  EXPECT_NE(read_time_scale((dir / "bad.json").string()).error.find("above 0"), std::string::npos);
  EXPECT_NE(
      read_time_scale((dir / "missing.json").string()).error.find("missing.json does not exist"),
      std::string::npos);
}

TEST(DriversDeviceClockHil, SnapshotsAndJobTimesAreInCellsimsDeviceTime) {
  testing::CellsimProcess sim;
  ASSERT_TRUE(sim.start({"--time-scale", "20"})) << sim.stderr_text();
  const TimeScaleRead scale = read_time_scale((sim.state_dir / "endpoints.json").string());
  ASSERT_TRUE(scale.error.empty()) << scale.error;
  ASSERT_DOUBLE_EQ(scale.time_scale, 20);
  const DeviceClock clock(scale.time_scale);
  boost::asio::io_context io;

  ModbusBusOptions bus_options;
  bus_options.endpoint.port = sim.dispenser_port;
  ModbusBus bus(io, bus_options);
  bus.start();
  ModbusDispenserOptions dispenser_options;
  dispenser_options.slave_id = sim.dispenser_unit;
  dispenser_options.clock = &clock;
  ModbusDispenser dispenser(io, bus, dispenser_options);
  std::vector<DeviceEvent> events;
  dispenser.set_event_handler([&](const DeviceEvent& e) { events.push_back(e); });
  bool active = false;
  dispenser.activate([&](std::error_code ec) { active = !ec; });
  ASSERT_TRUE(run_until(
      io, [&] { return active; }, 3s));
  const auto first = dispenser.read().time;
  const auto wall_first = std::chrono::steady_clock::now();
  ASSERT_TRUE(run_until(
      io, [&] { return dispenser.read().time > first + 5s; }, 2s))
      << "snapshots should advance 20 device s per wall s";
  const double ratio = DeviceClock::seconds_between(first, dispenser.read().time) /
                       wall_s(wall_first, std::chrono::steady_clock::now());
  EXPECT_GT(ratio, 10);  // polls every 0.25 s wall: within one poll of 20
  ASSERT_FALSE(events.empty());
  EXPECT_LE(events.front().time, clock.now());
  EXPECT_GT(events.front().time, clock.now() - 60s);

  MarlinHostOptions printer_options;
  printer_options.serial.port = sim.printer_link;
  printer_options.start_wait_s = 0.1;
  printer_options.clock = &clock;
  MarlinHost printer(io, printer_options);
  bool synced = false;
  printer.activate([&](std::error_code ec) { synced = !ec; });
  ASSERT_TRUE(run_until(
      io, [&] { return synced; }, 3s));
  std::error_code result = make_error_code(DriverError::kBusy);
  JobSummary summary;
  printer.stream(make_gcode_job({"G4 S10"}), [&](std::error_code ec, const JobSummary& s) {
    result = ec;
    summary = s;
  });
  ASSERT_TRUE(run_until(
      io, [&] { return result != make_error_code(DriverError::kBusy); }, 5s));
  ASSERT_FALSE(result);
  EXPECT_NEAR(summary.duration_s, 10, 3);  // a 10 s dwell takes 10 device s (0.5 wall s)
  EXPECT_GT(printer.read().time, first);
}

}  // namespace
}  // namespace flexcast::drivers
