// Runs the text scripts in tests/sim/scripts against the simulated Marlin firmware.
#include <gtest/gtest.h>

#include <deque>
#include <fstream>
#include <optional>
#include <string>

#include "firmware_protocols/marlin/line_framing.h"
#include "sim/printer/marlin_printer.h"

namespace flexcast::sim {
namespace {

void run_script(const std::string& name) {
  std::ifstream script(std::string(FLEXCAST_SOURCE_DIR) + "/tests/sim/scripts/" + name);
  ASSERT_TRUE(script) << name;
  PrinterOptions options;
  std::optional<MarlinPrinter> booted;
  auto printer_ref = [&]() -> MarlinPrinter& {
    if (!booted) booted.emplace(options);
    return *booted;
  };
  double now = 0;
  std::deque<std::string> lines;
  std::string pending;
  auto collect = [&] {
    pending += printer_ref().take_output();
    for (auto eol = pending.find('\n'); eol != std::string::npos; eol = pending.find('\n')) {
      lines.push_back(pending.substr(0, eol));
      pending.erase(0, eol + 1);
    }
  };
  std::string step;
  int number = 0;
  while (std::getline(script, step)) {
    ++number;
    if (step.empty() || step[0] == '#') continue;
    SCOPED_TRACE(name + ":" + std::to_string(number) + ": " + step);
    if (step == "! advanced_ok") {
      options.advanced_ok = true;
    } else if (step.rfind("! faults ", 0) == 0) {
      const FaultParseResult faults = parse_fault_spec(step.substr(9));
      ASSERT_EQ(faults.error, "");
      options.faults = faults.faults.printer;
    } else if (step.rfind("@ ", 0) == 0) {
      now = std::stod(step.substr(2));
      printer_ref().advance(now);
    } else if (step.rfind(">> ", 0) == 0) {
      const auto space = step.find(' ', 3);
      printer_ref().receive(
          marlin::frame_line(std::stol(step.substr(3, space - 3)), step.substr(space + 1)) + "\n",
          now);
    } else if (step.rfind("> ", 0) == 0) {
      printer_ref().receive(step.substr(2) + "\n", now);
    } else if (step == "<.") {
      collect();
      EXPECT_TRUE(lines.empty()) << "unexpected output: " << (lines.empty() ? "" : lines.front());
      lines.clear();
    } else if (step.rfind("<^ ", 0) == 0 || step.rfind("< ", 0) == 0) {
      collect();
      const bool prefix = step[1] == '^';
      const std::string expected = step.substr(prefix ? 3 : 2);
      ASSERT_FALSE(lines.empty()) << "no output, expected " << expected;
      if (prefix) {
        EXPECT_EQ(lines.front().rfind(expected, 0), 0u) << lines.front();
      } else {
        EXPECT_EQ(lines.front(), expected);
      }
      lines.pop_front();
    } else {
      FAIL() << "bad script line";
    }
  }
}

TEST(SimPrinterScript, PrinterProtocol) {
  run_script("printer_protocol.txt");
}
TEST(SimPrinterScript, AdvancedOkAndFullPlanner) {
  run_script("printer_advanced_ok.txt");
}

}  // namespace
}  // namespace flexcast::sim
