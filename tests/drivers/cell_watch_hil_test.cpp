// Telemetry of the whole simulated cell on one io_context: a CellWatch samples the printer, the
// dispenser and the tilt table (real drivers, cellsim over its pty and Modbus TCP), every sample
// timed by the drivers' clock, and stops when told.
#include "drivers/cell_watch.h"

#include <gtest/gtest.h>

#include <boost/asio/io_context.hpp>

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

TEST(DriversCellWatchHil, SamplesEveryDeviceWithItsTimeUntilStopped) {
  testing::CellsimProcess sim;
  ASSERT_TRUE(sim.start({"--time-scale", "10"})) << sim.stderr_text();
  const DeviceClock clock(sim.time_scale);
  boost::asio::io_context io;
  testing::SimCellOptions options;
  options.printer.start_wait_s = 0.1;
  options.printer.clock = &clock;
  options.dispenser.clock = &clock;
  options.tilt.clock = &clock;
  testing::SimCell cell(io, sim, options);
  const std::error_code activated = cell.activate(io, 5s);
  ASSERT_FALSE(activated) << activated.message();
  MarlinHost& printer = cell.printer;
  ModbusDispenser& dispenser = cell.dispenser;
  ModbusTiltTable& tilt = cell.tilt;

  std::vector<CellSnapshot> samples;
  CellWatch watch(io, {&printer, &dispenser, &tilt}, 100ms,
                  [&](const CellSnapshot& s) { samples.push_back(s); });
  ASSERT_TRUE(run_until(
      io, [&] { return samples.size() >= 8; }, 3s));
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const CellSnapshot& s = samples[i];
    ASSERT_TRUE(s.printer && s.dispenser && s.tilt) << "sample " << i;
    EXPECT_EQ(s.sequence, i);
    EXPECT_EQ(s.printer->state, PrinterState::kIdle);
    EXPECT_EQ(s.dispenser->state, DispenserState::kIdle);
    EXPECT_EQ(s.tilt->state, TiltState::kIdle);
    if (i == 0) continue;
    EXPECT_GT(s.printer->time, samples[i - 1].printer->time);      // taken now, in device time
    EXPECT_GE(s.dispenser->time, samples[i - 1].dispenser->time);  // when last polled
    EXPECT_GE(s.tilt->time, samples[i - 1].tilt->time);
  }
  // 100 ms of wall time between samples is one device second at time scale 10.
  const double device_s =
      DeviceClock::seconds_between(samples.front().printer->time, samples.back().printer->time);
  EXPECT_NEAR(device_s / static_cast<double>(samples.size() - 1), 1.0, 0.5);
  EXPECT_GT(samples.back().dispenser->time, samples.front().dispenser->time);

  watch.stop();
  const std::size_t taken = samples.size();
  testing::run_for(io, 300ms);
  EXPECT_EQ(samples.size(), taken);
}

}  // namespace
}  // namespace flexcast::drivers
