// The simulated Marlin firmware at fixed device times: framing errors, queue and planner,
// waits, keep-alives, temperatures, and every printer fault key.
#include "sim/printer/marlin_printer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <random>

#include "firmware_protocols/marlin/line_framing.h"

namespace flexcast::sim {
namespace {

using marlin::frame_line;

std::string numbered(long n, const std::string& command) {
  return frame_line(n, command) + "\n";
}

// Boots a printer and discards its banner.
MarlinPrinter booted(PrinterOptions options = {}) {
  MarlinPrinter printer(options);
  printer.advance(0);
  EXPECT_EQ(printer.take_output().rfind("start\n", 0), 0u);
  return printer;
}

// What the printer writes while it runs on to device time `t_s`.
std::string output_until(MarlinPrinter& p, double t_s) {
  p.advance(t_s);
  return p.take_output();
}

std::size_t count(const std::string& text, const std::string& part) {
  std::size_t n = 0;
  for (auto at = text.find(part); at != std::string::npos; at = text.find(part, at + 1)) ++n;
  return n;
}

TEST(SimMarlinPrinter, AcceptsNumberedLinesAndLogsThem) {
  MarlinPrinter p = booted();
  p.receive(numbered(1, "G90") + numbered(2, "M104 S200"), 0.1);
  EXPECT_EQ(p.take_output(), "ok\nok\n");
  const auto executed = p.take_executed();
  ASSERT_EQ(executed.size(), 2u);
  EXPECT_EQ(executed[0], "G90");
  EXPECT_EQ(executed[1], "M104 S200");
}

TEST(SimMarlinPrinter, RefusesBadLinesWithMarlinsExactLines) {
  MarlinPrinter p = booted();
  p.receive(numbered(1, "G90"), 0.1);
  p.take_output();
  std::string bad = numbered(2, "G1 X5");
  bad[3] = 'Y';
  p.receive(bad, 0.2);
  EXPECT_EQ(p.take_output(), "Error:checksum mismatch, Last Line: 1\nResend: 2\nok\n");
  p.receive(numbered(3, "G1 X5"), 0.3);
  EXPECT_EQ(p.take_output(),
            "Error:Line Number is not Last Line Number+1, Last Line: 1\nResend: 2\nok\n");
  p.receive("N2 G1 X5\n", 0.4);
  EXPECT_EQ(p.take_output(), "Error:No Checksum with line number, Last Line: 1\nResend: 2\nok\n");
  p.receive(numbered(2, "G1 X5"), 0.5);
  EXPECT_EQ(p.take_output(), "ok\n");
  EXPECT_EQ(p.stats().line_errors, 3u);
}

TEST(SimMarlinPrinter, UnknownCommandsAreEchoed) {
  MarlinPrinter p = booted();
  p.receive("M999 S1\n", 0.1);
  EXPECT_EQ(p.take_output(), "echo:Unknown command: \"M999 S1\"\nok\n");
}

TEST(SimMarlinPrinter, OkMeansPlannedAndM400WaitsForTheMotion) {
  MarlinPrinter p = booted();
  // 100 mm at 100 mm/s with 1500 mm/s²: 1 s + 0.0667 s.
  p.receive("G1 X100 F6000\nM400\n", 0.0);
  EXPECT_EQ(p.take_output(), "ok\n");
  EXPECT_EQ(output_until(p, 1.0), "");
  EXPECT_NEAR(p.next_event_s(), 1.0 + 1.0 / 15.0, 1e-6);
  EXPECT_EQ(output_until(p, p.next_event_s()), "ok\n");
}

TEST(SimMarlinPrinter, PlannerHoldsSixteenMovesAndQueueFour) {
  MarlinPrinter p = booted();
  std::string moves;
  for (int i = 1; i <= 24; ++i) moves += "G1 X" + std::to_string(i * 10) + " F600\n";
  p.receive(moves, 0.0);
  // 16 moves planned, the 17th waits for a free block; while it blocks, Marlin's loop reads
  // nothing more, so the lines that arrive meanwhile stay in the RX buffer.
  EXPECT_EQ(count(p.take_output(), "ok\n"), 16u);
  EXPECT_EQ(p.planned_moves(), 16u);
  EXPECT_EQ(p.take_executed().size(), 17u);  // 16 planned and the one waiting for a block
  EXPECT_EQ(p.queued_commands(), 0u);
  std::string later;  // lines 18 to 24
  for (int i = 18; i <= 24; ++i) later += "G1 X" + std::to_string(i * 10) + " F600\n";
  EXPECT_EQ(p.rx_bytes(), later.size());
  const double first_done = p.next_event_s();
  p.advance(first_done);
  EXPECT_EQ(count(p.take_output(), "ok\n"), 1u);
  // One block freed: the waiting move is planned, the loop fills the 4-command queue (BUFSIZE)
  // from RX and runs its first, which waits in turn: 1 executing and 3 behind it, 3 left in RX.
  EXPECT_EQ(p.take_executed(), std::vector<std::string>{"G1 X180 F600"});
  EXPECT_EQ(p.queued_commands(), 3u);
  EXPECT_EQ(p.rx_bytes(), std::string("G1 X220 F600\nG1 X230 F600\nG1 X240 F600\n").size());
  EXPECT_EQ(p.planned_moves(), 16u);
  EXPECT_EQ(p.stats().bytes_dropped, 0u);
}

TEST(SimMarlinPrinter, ReceiveBufferOverrunDropsBytes) {
  MarlinPrinter p = booted();
  p.receive("G4 S30\n", 0.0);  // blocks the executor: nothing more is read from RX
  std::string flood;
  for (int i = 0; i < 40; ++i) flood += "G1 X1 Y1\n";  // 360 bytes
  p.receive(flood, 0.1);
  EXPECT_EQ(p.stats().bytes_dropped, flood.size() - marlin::kRxBufferBytes);
}

TEST(SimMarlinPrinter, LongCommandsSendBusyKeepAlives) {
  MarlinPrinter p = booted();
  p.receive("G4 S5\n", 0.0);
  p.take_output();
  EXPECT_EQ(output_until(p, 2.01), "echo:busy: processing\n");
  EXPECT_EQ(output_until(p, 4.02), "echo:busy: processing\n");
  EXPECT_EQ(output_until(p, 5.0), "ok\n");
}

TEST(SimMarlinPrinter, HeatsFirstOrderAndM109WaitsForTemperature) {
  MarlinPrinter p = booted();
  p.receive("M109 S200\n", 0.0);
  // 15 s time constant: within 1 °C after 15·ln(175) ≈ 77.5 s, then 10 s residency.
  const std::string during = output_until(p, 60);
  EXPECT_NE(during.find(" W:?"), std::string::npos);
  EXPECT_EQ(during.find("ok"), std::string::npos);
  EXPECT_NEAR(p.hotend_c(60), 200 - 175 * std::exp(-60.0 / 15), 1e-6);
  EXPECT_NE(output_until(p, 88).find("ok\n"), std::string::npos);
  p.receive("M105\n", 88);
  EXPECT_EQ(p.take_output().rfind("ok T:199.", 0), 0u);
}

TEST(SimMarlinPrinter, AutoReportsTemperatures) {
  MarlinPrinter p = booted();
  p.receive("M155 S1\n", 0.0);
  p.take_output();
  EXPECT_EQ(output_until(p, 1.0), " T:25.00 /0.00 B:25.00 /0.00 @:0 B@:0\n");
}

TEST(SimMarlinPrinter, EmergencyStopActsAtOnce) {
  MarlinPrinter p = booted();
  p.receive("G4 S30\nM112\n", 0.0);
  EXPECT_NE(p.take_output().find("Error:Printer halted. kill() called!\n"), std::string::npos);
  EXPECT_TRUE(p.halted());
  p.receive("M105\n", 1.0);
  EXPECT_EQ(p.take_output(), "");
}

TEST(SimMarlinPrinter, FaultCorruptGivesChecksumErrorsAndResends) {
  PrinterOptions options;
  options.faults.corrupt_probability = 1.0;
  MarlinPrinter p = booted(options);
  p.receive(numbered(1, "G1 X10 Y20"), 0.1);
  const std::string out = p.take_output();
  EXPECT_NE(out.find("Error:"), std::string::npos);
  EXPECT_NE(out.find("Resend: 1\n"), std::string::npos);
  EXPECT_TRUE(p.take_executed().empty());
}

TEST(SimMarlinPrinter, FaultCorruptIsSeededAndReproducible) {
  PrinterOptions options;
  options.faults.corrupt_probability = 0.3;
  options.seed = 42;
  auto run = [&] {
    MarlinPrinter p = booted(options);
    std::string all;
    double t = 0;
    for (int n = 1; n <= 50; ++n) {
      for (int attempt = 0; attempt < 20; ++attempt) {  // a host honouring Resend
        p.receive(numbered(n, "G92 X" + std::to_string(n)), t += 0.01);
        const std::string out = p.take_output();
        all += out;
        if (out.find("Resend:") == std::string::npos) break;
      }
    }
    EXPECT_EQ(p.take_executed().size(), 50u);
    return all;
  };
  const std::string first = run();
  EXPECT_EQ(first, run());
  const std::size_t errors = count(first, "Resend:");
  EXPECT_GT(errors, 8u);  // about 50 · 0.3 / 0.7 ≈ 21
  EXPECT_LT(errors, 40u);
}

TEST(SimMarlinPrinter, FaultDropOkLosesTheOkButRunsTheCommand) {
  PrinterOptions options;
  options.faults.drop_ok_probability = 1.0;
  MarlinPrinter p = booted(options);
  p.receive(numbered(1, "M104 S100"), 0.1);
  EXPECT_EQ(p.take_output(), "");
  EXPECT_EQ(p.take_executed().size(), 1u);
  EXPECT_EQ(p.stats().oks_dropped, 1u);
}

TEST(SimMarlinPrinter, FaultResetAtLineReboots) {
  PrinterOptions options;
  options.faults.reset_at_line = 3;
  MarlinPrinter p = booted(options);
  p.receive(numbered(1, "G90") + numbered(2, "G1 X5"), 0.1);
  p.take_output();
  p.receive(numbered(3, "G1 X6"), 0.2);
  EXPECT_EQ(p.take_output(), "");  // booting
  EXPECT_EQ(output_until(p, 0.2 + options.boot_time_wall_s).rfind("start\n", 0), 0u);
  EXPECT_EQ(p.stats().resets, 1u);
  // Line numbers start again at 1 after the reset.
  p.receive(numbered(1, "G90"), 1.0);
  EXPECT_EQ(p.take_output(), "ok\n");
}

TEST(SimMarlinPrinter, FaultThermalRunawayHalts) {
  PrinterOptions options;
  options.faults.thermal_runaway_at_s = 5;
  MarlinPrinter p = booted(options);
  p.receive("M104 S200\n", 0.0);
  p.take_output();
  EXPECT_DOUBLE_EQ(p.next_event_s(), 5);
  EXPECT_EQ(output_until(p, 5),
            "Error:Thermal Runaway, system stopped! Heater_ID: 0\nError:Printer halted. kill() "
            "called!\n");
  EXPECT_TRUE(p.halted());
}

// Runs `p` from `t` through its own events until `done(output so far)`, at most `steps` events.
std::string run_until_output(MarlinPrinter& p, double& t,
                             const std::function<bool(const std::string&)>& done,
                             int steps = 10000) {
  std::string out = p.take_output();
  for (int i = 0; i < steps && !done(out); ++i) {
    const double next = p.next_event_s();
    t = std::isfinite(next) ? std::max(t, next) : t + 1;
    p.advance(t);
    out += p.take_output();
  }
  return out;
}

TEST(SimMarlinPrinter, GarbageLeavesItAnsweringM105) {
  MarlinPrinter p = booted();
  std::mt19937 rng(3);
  std::string junk;
  for (int i = 0; i < 20000; ++i) junk += static_cast<char>(rng() % 256);
  for (std::size_t at = 0; at < junk.size(); at += 97) p.receive(junk.substr(at, 97), at * 1e-4);
  double t = 1000;
  p.advance(t);
  ASSERT_FALSE(p.halted()) << "the junk of seed 3 holds no M112; a halt is a parser bug";
  // End any wait the junk started (M0, M109, a dwell) and any half line, let the queue drain.
  p.receive("\nM108\n", t);
  run_until_output(p, t, [&](const std::string&) {
    return p.queued_commands() == 0 && p.rx_bytes() == 0 && !std::isfinite(p.next_event_s());
  });
  p.receive("\nM105\n", t);
  const std::string out = run_until_output(
      p, t, [](const std::string& o) { return o.find("ok T:") != std::string::npos; });
  const auto at = out.find("ok T:");
  ASSERT_NE(at, std::string::npos) << "no M105 answer after the garbage: " << out;
  const std::string line = out.substr(at, out.find('\n', at) - at);
  // The answer reports the model's real hotend temperature and target, in Marlin's format.
  double hotend = 0, target = 0;
  ASSERT_EQ(std::sscanf(line.c_str(), "ok T:%lf /%lf B:", &hotend, &target), 2) << line;
  EXPECT_NEAR(hotend, p.hotend_c(t), 0.01) << line;
  EXPECT_NE(line.find(" B:"), std::string::npos) << line;
}

}  // namespace
}  // namespace flexcast::sim

namespace flexcast::sim {
namespace {

// M114's "X:.. Y:.. Z:.." after everything before it (a fresh take of the output).
std::string position_after(MarlinPrinter& p, const std::string& commands, double& t) {
  p.take_output();
  p.receive(commands + "M400\nM114\n", t);
  const std::string out = run_until_output(
      p, t, [](const std::string& o) { return o.find(" Count ") != std::string::npos; });
  const auto at = out.find("X:");
  return at == std::string::npos ? out : out.substr(at, out.find(" E:", at) - at);
}

TEST(SimMarlinPrinter, G60SavesThePositionAndG61GoesBackToItAxisByAxis) {
  MarlinPrinter p = booted();
  double t = 0;
  EXPECT_EQ(
      position_after(p, "G1 X10 Y20 Z0.3 F6000\nG60 S0\nG91\nG1 Z10 F600\nG90\nG1 X0 Y0\n", t),
      "X:0.00 Y:0.00 Z:10.30");
  // G61 is absolute whatever the mode, and moves only the axes it names.
  EXPECT_EQ(position_after(p, "G91\nG61 S0 X Y F6000\n", t), "X:10.00 Y:20.00 Z:10.30");
  EXPECT_EQ(position_after(p, "G61 S0 Z F600\nG90\n", t), "X:10.00 Y:20.00 Z:0.30");
  EXPECT_EQ(position_after(p, "G1 X50 Z5\nG61\n", t), "X:10.00 Y:20.00 Z:0.30");  // all of XYZ
  EXPECT_EQ(position_after(p, "G61 S0 X5\n", t), "X:15.00 Y:20.00 Z:0.30");       // saved + offset
  p.take_output();
  p.receive("G60 S3\n", t);
  EXPECT_EQ(p.take_output(), "echo:Invalid slot. Total: 1\nok\n");
}

TEST(SimMarlinPrinter, M0WaitsForTheUserUntilM108) {
  MarlinPrinter p = booted();
  p.receive("M0\n", 0.0);
  p.take_output();
  EXPECT_EQ(output_until(p, 2.01), "echo:busy: paused for user\n");
  p.receive("M108\n", 3.0);  // emergency parser: continues at once
  const std::string out = p.take_output();
  EXPECT_EQ(out, "ok\nok\n");  // M0 done, then M108's own ok
}

TEST(SimMarlinPrinter, FaultCorruptReplyGarblesReplyLines) {
  PrinterOptions options;
  options.faults.corrupt_reply_probability = 1.0;
  MarlinPrinter p(options);
  p.advance(0);
  p.take_output();  // the banner, garbled too
  p.receive("M104 S10\nM104 S20\n", 0.1);
  const std::string out = p.take_output();
  EXPECT_EQ(out.size(), 6u);
  EXPECT_NE(out, "ok\nok\n");
  EXPECT_EQ(std::count(out.begin(), out.end(), '#'), 2);
}

}  // namespace
}  // namespace flexcast::sim
