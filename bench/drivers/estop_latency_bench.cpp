// Emergency-stop latency of the whole simulated cell at time scale 1, median and worst of N
// (default 100): each round starts a fresh cellsim (a halted Marlin needs a reboot), fills the
// printer's queue behind an M109, starts a shot, then calls emergency_stop_all and measures
// (a) until every device acknowledged (M112 on the wire, Modbus replies) and (b) until the
// simulator's logs show the effect (M112 executed, the shot logged as stopped).
#include <algorithm>
#include <boost/asio/io_context.hpp>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "drivers/dispenser/modbus_dispenser.h"
#include "drivers/emergency_stop.h"
#include "drivers/printer/marlin_host.h"
#include "drivers/tilt/modbus_tilt_table.h"
#include "tests/drivers/helpers/cellsim_process.h"
#include "tests/drivers/helpers/hil.h"
#include "tests/drivers/helpers/sim_cell.h"

namespace {

using namespace flexcast::drivers;
using namespace std::chrono_literals;

bool round_trip(double& delivered_ms, double& effect_ms) {
  testing::CellsimProcess sim;
  if (!sim.start({"--time-scale", "1", "--advanced-ok"})) return false;
  boost::asio::io_context io;
  testing::SimCellOptions options;
  options.printer.start_wait_s = 0.05;
  options.printer.window_lines = 4;
  options.bus.response_timeout_s = 0.1;
  options.dispenser.poll_interval_s = 0.05;
  testing::SimCell cell(io, sim, options);
  if (cell.activate(io, 5s)) return false;
  MarlinHost& printer = cell.printer;
  ModbusDispenser& dispenser = cell.dispenser;
  ModbusTiltTable& tilt = cell.tilt;
  printer.stream(
      make_gcode_job({"M104 S200", "M109 S200", "G28", "G1 X10 F3000", "G1 X20", "G1 X30"}),
      [](std::error_code, const JobSummary&) {});
  ShotRequest shot;
  shot.shot_id = 1;
  shot.volume_ml = 100;
  dispenser.shot(shot, [](std::error_code, const ShotResult&) {});
  if (!testing::run_until(
          io,
          [&] {
            const DispenserState s = dispenser.read().state;
            return (s == DispenserState::kPriming || s == DispenserState::kDosing) &&
                   printer.read().link.lines_sent >= 5;
          },
          5s)) {
    return false;
  }
  bool stopped = false;
  EmergencyStopReport report;
  const auto start = std::chrono::steady_clock::now();
  emergency_stop_all({&printer, &dispenser, &tilt}, [&](const EmergencyStopReport& r) {
    report = r;
    stopped = true;
  });
  bool printer_seen = false, shot_seen = false;
  const auto deadline = start + 2s;
  while ((!printer_seen || !shot_seen) && std::chrono::steady_clock::now() < deadline) {
    io.poll();
    if (!printer_seen) {
      const auto log = sim.log_lines("printer_executed.gcode");
      printer_seen = std::find(log.begin(), log.end(), "M112") != log.end();
    }
    if (!shot_seen) shot_seen = sim.log_lines("dispenser_shots.csv").size() == 2;
  }
  effect_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  testing::run_until(
      io, [&] { return stopped; }, 2s);
  delivered_ms = report.total_ms;
  return stopped && report.all_delivered() && printer_seen && shot_seen;
}

void summary(const char* what, std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const double median =
      v.size() % 2 ? v[v.size() / 2] : (v[v.size() / 2 - 1] + v[v.size() / 2]) / 2;
  std::printf("%-34s median %6.2f ms  p90 %6.2f ms  worst %6.2f ms\n", what, median,
              v[v.size() * 9 / 10], v.back());
}

}  // namespace

int main(int argc, char** argv) {
  const int rounds = argc > 1 ? std::atoi(argv[1]) : 100;
  std::vector<double> delivered, effect;
  int failed = 0;
  for (int i = 0; i < rounds; ++i) {
    double d = 0, e = 0;
    if (round_trip(d, e)) {
      delivered.push_back(d);
      effect.push_back(e);
    } else {
      ++failed;
    }
  }
  std::printf(
      "emergency stop, time scale 1, printer queue full + shot running, %zu rounds (%d failed)\n",
      delivered.size(), failed);
  if (delivered.empty()) return 1;
  summary("all devices acknowledged", delivered);
  summary("effect seen in cellsim's logs", effect);
  return failed == 0 ? 0 : 1;
}
