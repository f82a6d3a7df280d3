#include "drivers/printer/gcode_job.h"

#include <cctype>
#include <charconv>
#include <fstream>

#include "firmware_protocols/marlin/line_framing.h"

namespace flexcast::drivers {
namespace {

// Longest command that still fits Marlin's MAX_CMD_SIZE once framed as "N<8 digits> ...*255".
constexpr std::size_t kMaxCommandChars = marlin::kMaxCommandBytes - 16;

}  // namespace

std::size_t GcodeJob::command_bytes() const {
  std::size_t total = 0;
  for (const std::string& c : commands) total += c.size() + 1;
  return total;
}

std::optional<double> parse_slicer_duration(std::string_view text) {
  double total = 0;
  bool any = false;
  std::size_t i = 0;
  while (i < text.size()) {
    while (i < text.size() && text[i] == ' ') ++i;
    if (i == text.size()) break;
    long value = 0;
    auto [ptr, ec] = std::from_chars(text.data() + i, text.data() + text.size(), value);
    if (ec != std::errc()) return std::nullopt;
    i = static_cast<std::size_t>(ptr - text.data());
    if (i == text.size()) return std::nullopt;
    switch (text[i]) {
      case 'd':
        total += value * 86400.0;
        break;
      case 'h':
        total += value * 3600.0;
        break;
      case 'm':
        total += value * 60.0;
        break;
      case 's':
        total += value;
        break;
      default:
        return std::nullopt;
    }
    ++i;
    any = true;
  }
  if (!any) return std::nullopt;
  return total;
}

std::optional<double> m73_remaining_min(std::string_view command) {
  if (command.rfind("M73", 0) != 0 || (command.size() > 3 && command[3] != ' '))
    return std::nullopt;
  const auto r = command.find(" R");
  if (r == std::string_view::npos) return std::nullopt;
  double minutes = 0;
  auto [ptr, ec] =
      std::from_chars(command.data() + r + 2, command.data() + command.size(), minutes);
  if (ec != std::errc()) return std::nullopt;
  return minutes;
}

GcodeJob make_gcode_job(const std::vector<std::string>& commands, std::string name) {
  GcodeJob job;
  job.name = std::move(name);
  long line = 0;
  for (const std::string& raw : commands) {
    ++line;
    std::string command = marlin::strip_comment(raw);
    if (command.empty()) continue;
    job.commands.push_back(std::move(command));
    job.source_lines.push_back(line);
  }
  return job;
}

GcodeLoadResult load_gcode_file(const std::string& path) {
  GcodeLoadResult result;
  std::ifstream in(path);
  if (!in) {
    result.error = "cannot read G-code file " + path;
    return result;
  }
  GcodeJob& job = result.job;
  job.name = path;
  std::string raw;
  long line = 0;
  constexpr std::string_view kEstimate = "estimated printing time (normal mode) =";
  while (std::getline(in, raw)) {
    ++line;
    if (const auto at = raw.find(kEstimate); at != std::string::npos && raw.find(';') < at) {
      job.estimated_time_s = parse_slicer_duration(raw.substr(at + kEstimate.size()));
    }
    std::string command = marlin::strip_comment(raw);
    if (command.empty()) continue;
    if (command.size() > kMaxCommandChars) {
      result.error =
          path + ":" + std::to_string(line) + ": command of " + std::to_string(command.size()) +
          " characters is longer than Marlin accepts (" + std::to_string(kMaxCommandChars) + ")";
      return result;
    }
    job.commands.push_back(std::move(command));
    job.source_lines.push_back(line);
  }
  return result;
}

namespace {

// True when `command` is `code` alone or followed by a space ("G1" matches "G1 X2", not "G10").
bool is_code(std::string_view command, std::string_view code) {
  return command.substr(0, code.size()) == code &&
         (command.size() == code.size() || command[code.size()] == ' ');
}

}  // namespace

void JobModes::note(std::string_view command) {
  if (is_code(command, "G90") || is_code(command, "G91")) {
    positioning = std::string(command.substr(0, 3));
  } else if (is_code(command, "M82") || is_code(command, "M83")) {
    extrusion = std::string(command.substr(0, 3));
  } else if (is_code(command, "G0") || is_code(command, "G1") || is_code(command, "G2") ||
             is_code(command, "G3")) {
    const auto at = command.find(" F");
    if (at == std::string_view::npos) return;
    const auto end = command.find(' ', at + 1);
    feedrate =
        std::string(command.substr(at + 1, end == std::string_view::npos ? end : end - at - 1));
  }
}

std::vector<std::string> JobModes::restore_commands() const {
  std::vector<std::string> commands = {positioning};
  if (!extrusion.empty()) commands.push_back(extrusion);
  if (!feedrate.empty()) commands.push_back("G1 " + feedrate);
  return commands;
}

}  // namespace flexcast::drivers
