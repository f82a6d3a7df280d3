// The host-side codecs (SendWindow, LineSplitter, parse_response) driving the simulated
// firmware over a noisy line: no G-code line lost or run twice.
#include <gtest/gtest.h>

#include "firmware_protocols/marlin/response_parser.h"
#include "firmware_protocols/marlin/send_window.h"
#include "sim/printer/marlin_printer.h"

namespace flexcast::sim {
namespace {

std::vector<std::string> stream(std::size_t max_in_flight, double corrupt, std::uint64_t seed) {
  PrinterOptions options;
  options.faults.corrupt_probability = corrupt;
  options.seed = seed;
  MarlinPrinter printer(options);
  marlin::SendWindow window({.max_in_flight = max_in_flight, .history_lines = 32});
  marlin::LineSplitter splitter;
  std::vector<std::string> commands;
  for (int i = 0; i < 300; ++i) commands.push_back("G1 X" + std::to_string(i % 50) + " F30000");
  std::size_t next = 0;
  double now = 0;
  printer.advance(now);
  printer.receive(window.reset(), now);
  for (int step = 0; step < 200000 && (next < commands.size() || window.in_flight() > 0); ++step) {
    now += 0.0005;
    printer.advance(now);
    splitter.push(printer.take_output());
    while (auto line = splitter.next_line()) {
      const marlin::Response r = marlin::parse_response(*line);
      if (r.kind == marlin::ResponseKind::kOk) {
        window.on_ok();
      } else if (r.kind == marlin::ResponseKind::kResend) {
        const marlin::ResendResult resend = window.on_resend(*r.line_number);
        EXPECT_NE(resend.action, marlin::ResendResult::Action::kOutOfWindow);
        for (const std::string& again : resend.lines) printer.receive(again, now);
      }
    }
    while (next < commands.size() && window.can_send())
      printer.receive(window.push(commands[next++]), now);
  }
  std::vector<std::string> executed = printer.take_executed();
  EXPECT_EQ(executed.front(), "M110 N0");
  executed.erase(executed.begin());
  EXPECT_EQ(executed, commands);
  EXPECT_GT(printer.stats().line_errors, 10u) << "the noisy line must force resends";
  return executed;
}

TEST(SimSendWindowAgainstPrinter, PingPongOnANoisyLine) {
  stream(1, 0.2, 5);
}

TEST(SimSendWindowAgainstPrinter, ThreeInFlightOnANoisyLine) {
  stream(3, 0.1, 6);
}

}  // namespace
}  // namespace flexcast::sim
