// Marlin reply parsing, driven by the text script scripts/marlin_responses.txt, plus the splitter.
#include "firmware_protocols/marlin/response_parser.h"

#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <sstream>

namespace flexcast::marlin {
namespace {

std::string kind_name(ResponseKind kind) {
  switch (kind) {
    case ResponseKind::kOk:
      return "ok";
    case ResponseKind::kResend:
      return "resend";
    case ResponseKind::kBusy:
      return "busy";
    case ResponseKind::kPausedForUser:
      return "paused";
    case ResponseKind::kWait:
      return "wait";
    case ResponseKind::kEcho:
      return "echo";
    case ResponseKind::kUnknownCommand:
      return "unknown";
    case ResponseKind::kError:
      return "error";
    case ResponseKind::kTemperature:
      return "temperature";
    case ResponseKind::kStart:
      return "start";
    case ResponseKind::kOther:
      return "other";
  }
  return "?";
}

std::string error_name(ErrorKind kind) {
  switch (kind) {
    case ErrorKind::kNone:
      return "none";
    case ErrorKind::kChecksumMismatch:
      return "checksum";
    case ErrorKind::kWrongLineNumber:
      return "line_number";
    case ErrorKind::kNoChecksum:
      return "no_checksum";
    case ErrorKind::kThermalRunaway:
      return "thermal_runaway";
    case ErrorKind::kHeatingFailed:
      return "heating_failed";
    case ErrorKind::kMaxTemp:
      return "maxtemp";
    case ErrorKind::kMinTemp:
      return "mintemp";
    case ErrorKind::kKilled:
      return "killed";
    case ErrorKind::kOtherError:
      return "other";
  }
  return "?";
}

TEST(ProtoResponseParser, ScriptOfMarlinReplies) {
  std::ifstream script(std::string(FLEXCAST_SOURCE_DIR) +
                       "/tests/firmware_protocols/scripts/marlin_responses.txt");
  ASSERT_TRUE(script) << "script missing";
  std::string raw;
  int cases = 0;
  while (std::getline(script, raw)) {
    if (raw.empty() || raw[0] == '#') continue;
    const auto arrow = raw.find(" => ");
    ASSERT_NE(arrow, std::string::npos) << raw;
    const std::string line = raw.substr(0, arrow);
    std::istringstream expected(raw.substr(arrow + 4));
    std::string kind;
    expected >> kind;
    std::map<std::string, std::string> fields;
    std::string rest;
    std::getline(expected, rest);
    // key=value pairs; text= takes the rest of the line
    std::size_t pos = 0;
    while ((pos = rest.find_first_not_of(' ', pos)) != std::string::npos) {
      const auto eq = rest.find('=', pos);
      const std::string key = rest.substr(pos, eq - pos);
      if (key == "text") {
        fields[key] = rest.substr(eq + 1);
        break;
      }
      const auto end = rest.find(' ', eq);
      fields[key] =
          rest.substr(eq + 1, end == std::string::npos ? std::string::npos : end - eq - 1);
      pos = end;
    }
    SCOPED_TRACE(line);
    const Response r = parse_response(line);
    EXPECT_EQ(kind_name(r.kind), kind);
    if (fields.count("error")) {
      EXPECT_EQ(error_name(r.error), fields["error"]);
    }
    if (fields.count("n")) {
      ASSERT_TRUE(r.line_number.has_value());
      EXPECT_EQ(*r.line_number, std::stol(fields["n"]));
    }
    if (fields.count("p")) {
      EXPECT_EQ(r.planner_free.value_or(-1), std::stoi(fields["p"]));
    }
    if (fields.count("b")) {
      EXPECT_EQ(r.queue_free.value_or(-1), std::stoi(fields["b"]));
    }
    if (fields.count("t")) {
      ASSERT_TRUE(r.temperature && r.temperature->has_hotend);
      const auto slash = fields["t"].find('/');
      EXPECT_DOUBLE_EQ(r.temperature->hotend_c, std::stod(fields["t"].substr(0, slash)));
      EXPECT_DOUBLE_EQ(r.temperature->hotend_target_c, std::stod(fields["t"].substr(slash + 1)));
    }
    if (fields.count("bed")) {
      ASSERT_TRUE(r.temperature && r.temperature->has_bed);
      const auto slash = fields["bed"].find('/');
      EXPECT_DOUBLE_EQ(r.temperature->bed_c, std::stod(fields["bed"].substr(0, slash)));
      EXPECT_DOUBLE_EQ(r.temperature->bed_target_c, std::stod(fields["bed"].substr(slash + 1)));
    }
    if (fields.count("text")) {
      EXPECT_EQ(r.text, fields["text"]);
    }
    ++cases;
  }
  EXPECT_GE(cases, 25);
}

TEST(ProtoResponseParser, HaltingErrorsAreFlagged) {
  EXPECT_TRUE(parse_response("Error:Printer halted. kill() called!").halts());
  EXPECT_TRUE(parse_response("Error:Thermal Runaway, system stopped! Heater_ID: 0").halts());
  EXPECT_FALSE(parse_response("Error:checksum mismatch, Last Line: 3").halts());
}

// The simulator writes its reports with temperature_text(): the host must read back what it wrote.
TEST(ProtoResponseParser, AHeaterReportWrittenIsReadBack) {
  TemperatureReport written;
  written.hotend_c = 187.254;
  written.hotend_target_c = 200;
  written.bed_c = -3.5;  // a cold sensor below zero keeps its sign
  written.bed_target_c = 0;
  written.hotend_power = 127;
  written.bed_power = 0;
  const std::string text = temperature_text(written);
  EXPECT_EQ(text, "T:187.25 /200.00 B:-3.50 /0.00 @:127 B@:0");
  const Response r = parse_response("ok " + text);
  ASSERT_EQ(r.kind, ResponseKind::kOk);
  ASSERT_TRUE(r.temperature);
  EXPECT_TRUE(r.temperature->has_hotend);
  EXPECT_TRUE(r.temperature->has_bed);
  EXPECT_DOUBLE_EQ(r.temperature->hotend_c, 187.25);
  EXPECT_DOUBLE_EQ(r.temperature->hotend_target_c, 200);
  EXPECT_DOUBLE_EQ(r.temperature->bed_c, -3.5);
  EXPECT_EQ(r.temperature->hotend_power, 127);
  EXPECT_EQ(r.temperature->bed_power, 0);
  EXPECT_FALSE(r.temperature->heating_wait);
  EXPECT_FALSE(r.line_number) << "an ok with temperatures carries no ADVANCED_OK fields";
}

TEST(ProtoResponseParser, HeaterReportsCarryPowerAndTellAWaitFromAnAutoReport) {
  const Response wait = parse_response(" T:187.42 /200.00 B:59.80 /60.00 @:127 B@:40 W:?");
  ASSERT_TRUE(wait.temperature.has_value());
  EXPECT_EQ(wait.kind, ResponseKind::kTemperature);
  EXPECT_TRUE(wait.temperature->heating_wait);
  EXPECT_EQ(wait.temperature->hotend_power, 127);
  EXPECT_EQ(wait.temperature->bed_power, 40);
  EXPECT_DOUBLE_EQ(wait.temperature->hotend_c, 187.42);
  const Response counting = parse_response("T:199.6 /200.0 B:60.0 /60.0 @:64 B@:12 W:7");
  EXPECT_TRUE(counting.temperature->heating_wait);
  const Response auto_report = parse_response(" T:25.00 /0.00 B:25.00 /0.00 @:0 B@:0");
  ASSERT_TRUE(auto_report.temperature.has_value());
  EXPECT_FALSE(auto_report.temperature->heating_wait);
  EXPECT_EQ(auto_report.temperature->hotend_power, 0);
  const Response ok = parse_response("ok T:25.0 /0.0 B:25.0 /0.0 @:0 B@:0");
  EXPECT_FALSE(ok.temperature->heating_wait);
  EXPECT_FALSE(parse_temperatures("T:25.0 /0.0")->bed_power.has_value());
}

TEST(ProtoLineSplitter, KeepsPartialLinesAcrossPushes) {
  LineSplitter splitter;
  EXPECT_FALSE(splitter.push("o"));
  EXPECT_TRUE(splitter.push("k\r\nResend: 3\nbu"));
  EXPECT_EQ(splitter.next_line().value(), "ok");
  EXPECT_EQ(splitter.next_line().value(), "Resend: 3");
  EXPECT_FALSE(splitter.next_line().has_value());
  splitter.push("sy: processing\n");
  EXPECT_EQ(splitter.next_line().value(), "busy: processing");
}

}  // namespace
}  // namespace flexcast::marlin
