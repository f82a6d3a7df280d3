// The dispenser and the tilt table on one shared RTU line (cellsim's pty, 19200 8E1, one
// ModbusBus), both polled every 0.25 s, a shot pouring and the table rocking: the bus load
// (share of the line's time carrying frames) and the latency of a stop of both devices, issued at
// a random moment, from the call to the device's reply: p50, p99 and worst of N rounds.
//
//   bench_drivers_shared_line [ROUNDS=40]
#include <algorithm>
#include <boost/asio/io_context.hpp>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

#include "drivers/dispenser/modbus_dispenser.h"
#include "drivers/tilt/modbus_tilt_table.h"
#include "tests/drivers/helpers/cellsim_process.h"
#include "tests/drivers/helpers/hil.h"

namespace {

using namespace flexcast::drivers;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

constexpr int kBaud = 19200;
constexpr double kBitsPerByte = 11;  // start, 8 data, even parity, stop

double percentile(std::vector<double> values, double p) {
  if (values.empty()) return 0;
  std::sort(values.begin(), values.end());
  const auto index = static_cast<std::size_t>(p * static_cast<double>(values.size() - 1) + 0.5);
  return values[std::min(index, values.size() - 1)];
}

double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

struct Cell {
  boost::asio::io_context io;
  ModbusBus line;
  ModbusDispenser dispenser;
  ModbusTiltTable tilt;
  Cell(const ModbusBusOptions& bus, const ModbusDispenserOptions& d,
       const ModbusTiltTableOptions& t)
      : line(io, bus), dispenser(io, line, d), tilt(io, line, t) {}
  bool wait(const std::function<void(CompletionHandler)>& start) {
    std::error_code result = make_error_code(DriverError::kBusy);
    start([&](std::error_code ec) { result = ec; });
    testing::run_until(
        io, [&] { return result != make_error_code(DriverError::kBusy); }, 10s);
    return !result;
  }
};

// What the rounds measured.
struct Measured {
  std::vector<double> dispenser_ms, tilt_ms, both_ms;  // stop latencies, call to reply
  double load_line_s = 0;  // time the line carried frames while both devices ran, s
  double load_wall_s = 0;  // wall time of those windows, s
  int failed = 0;          // rounds whose shot or rock did not start
};

// Bus options: the pty line at kBaud, 0.2 s reply timeout; both devices polled every 0.25 s.
void cell_options(const testing::CellsimProcess& sim, ModbusBusOptions& bus,
                  ModbusDispenserOptions& d, ModbusTiltTableOptions& t) {
  bus.endpoint.kind = ModbusEndpoint::Kind::kRtu;
  bus.endpoint.device = sim.modbus_rtu_link;
  bus.endpoint.baud = kBaud;
  bus.response_timeout_s = 0.2;
  d.slave_id = sim.dispenser_unit;
  d.poll_interval_s = 0.25;
  t.slave_id = sim.tilt_unit;
  t.poll_interval_s = 0.25;
}

// One round: a shot and a rock start, the line is loaded for 0.5-0.75 s, then both are stopped.
// False when the table did not level (the bench cannot go on).
bool run_round(Cell& cell, int round, std::uint32_t shot_id, std::mt19937& rng, Measured& m) {
  bool shot_done = false, rock_done = false;
  std::error_code shot_ec, rock_ec;
  // Back to level first: a rock swings around the angle where the last stop left the table.
  if (!cell.wait([&](CompletionHandler h) { cell.tilt.move_to(0, h); })) {
    std::fprintf(stderr, "round %d: the table did not level\n", round);
    return false;
  }
  ShotRequest shot;
  shot.shot_id = shot_id;
  shot.volume_ml = 500;  // 50 s: always stopped before its end
  shot.flow_ml_per_s = 10;
  cell.dispenser.shot(shot, [&](std::error_code ec, const ShotResult&) {
    shot_ec = ec;
    shot_done = true;
  });
  cell.tilt.rock({5, 2, 100}, [&](std::error_code ec) {
    rock_ec = ec;
    rock_done = true;
  });
  if (!testing::run_until(
          cell.io,
          [&] {
            return cell.dispenser.read().state == DispenserState::kDosing &&
                   cell.tilt.read().state == TiltState::kRocking;
          },
          5s)) {
    std::fprintf(stderr, "round %d: shot (%s, %s) or rock (%s, %s) did not start\n", round,
                 to_string(cell.dispenser.read().state), shot_ec.message().c_str(),
                 to_string(cell.tilt.read().state), rock_ec.message().c_str());
    ++m.failed;
    cell.dispenser.stop([](std::error_code) {});
    cell.tilt.stop([](std::error_code) {});
    testing::run_until(
        cell.io, [&] { return shot_done && rock_done; }, 5s);
    return true;
  }
  // Bus load while both run and both are polled (and the shot and the rock are waited on).
  std::uniform_int_distribution<int> phase_ms(0, 250);
  const ModbusBusStats before = cell.line.stats();
  const auto window_start = Clock::now();
  testing::run_for(cell.io, std::chrono::milliseconds(500 + phase_ms(rng)));
  const ModbusBusStats after = cell.line.stats();
  m.load_line_s += static_cast<double>(after.wire_bytes - before.wire_bytes) * kBitsPerByte / kBaud;
  m.load_wall_s += ms_since(window_start) / 1000;

  const auto start = Clock::now();
  double d_ms = -1, t_ms = -1;
  cell.dispenser.stop([&](std::error_code ec) { d_ms = ec ? 1e9 : ms_since(start); });
  cell.tilt.stop([&](std::error_code ec) { t_ms = ec ? 1e9 : ms_since(start); });
  testing::run_until(
      cell.io, [&] { return d_ms >= 0 && t_ms >= 0 && shot_done && rock_done; }, 5s);
  m.dispenser_ms.push_back(d_ms);
  m.tilt_ms.push_back(t_ms);
  m.both_ms.push_back(std::max(d_ms, t_ms));
  return true;
}

void print_report(const Measured& m, int rounds, const ModbusBusStats& stats) {
  std::printf(
      "shared RTU line %d 8E1, dispenser + tilt polled every 0.25 s, shot + rocking, "
      "%d rounds (%d failed to start)\n",
      kBaud, rounds, m.failed);
  std::printf("bus load: %.1f %% of the line's time (%.3f s of frames in %.2f s)\n",
              100 * m.load_line_s / m.load_wall_s, m.load_line_s, m.load_wall_s);
  std::printf("stop latency, call to reply (ms):   p50     p99     max\n");
  std::printf("  dispenser STOP                  %6.1f  %6.1f  %6.1f\n",
              percentile(m.dispenser_ms, 0.5), percentile(m.dispenser_ms, 0.99),
              percentile(m.dispenser_ms, 1));
  std::printf("  tilt STOP                       %6.1f  %6.1f  %6.1f\n", percentile(m.tilt_ms, 0.5),
              percentile(m.tilt_ms, 0.99), percentile(m.tilt_ms, 1));
  std::printf("  both stopped                    %6.1f  %6.1f  %6.1f\n", percentile(m.both_ms, 0.5),
              percentile(m.both_ms, 0.99), percentile(m.both_ms, 1));
  std::printf("transactions %llu, timeouts %llu, retries %llu\n",
              static_cast<unsigned long long>(stats.transactions),
              static_cast<unsigned long long>(stats.timeouts),
              static_cast<unsigned long long>(stats.retries));
}

}  // namespace

int main(int argc, char** argv) {
  const int rounds = argc > 1 ? std::atoi(argv[1]) : 40;
  testing::CellsimProcess sim;
  if (!sim.start({"--time-scale", "1"})) {
    std::fprintf(stderr, "cellsim did not start\n");
    return 1;
  }
  ModbusBusOptions bus;
  ModbusDispenserOptions d;
  ModbusTiltTableOptions t;
  cell_options(sim, bus, d, t);
  Cell cell(bus, d, t);
  cell.line.start();
  if (!cell.wait([&](CompletionHandler h) { cell.dispenser.activate(h); }) ||
      !cell.wait([&](CompletionHandler h) { cell.tilt.activate(h); }) ||
      !cell.wait([&](CompletionHandler h) { cell.tilt.home(h); })) {
    std::fprintf(stderr, "activation or homing failed\n");
    return 1;
  }
  std::mt19937 rng(7);
  Measured measured;
  std::uint32_t shot_id = cell.dispenser.read().last_shot_id;
  for (int round = 0; round < rounds; ++round) {
    if (!run_round(cell, round, ++shot_id, rng, measured)) return 1;
  }
  print_report(measured, rounds, cell.line.stats());
  return 0;
}
