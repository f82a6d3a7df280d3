#include "planner/supportgen/prusa_slicer.h"

#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <sstream>

#include "planner/errors.h"

namespace flexcast {
namespace {

std::string quoted(const std::string& s) {
  std::string out = "'";
  for (char ch : s) out += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
  return out + "'";
}

std::string last_lines(const std::string& log, std::size_t n) {
  std::vector<std::string> lines;
  std::stringstream in(log);
  for (std::string line; std::getline(in, line);)
    if (line.find("[trace]") == std::string::npos && !line.empty()) lines.push_back(line);
  std::string out;
  for (std::size_t i = lines.size() > n ? lines.size() - n : 0; i < lines.size(); ++i)
    out += " | " + lines[i];
  return out;
}

/// The estimate's text if `line` is PrusaSlicer's normal-mode print-time line, else "".
std::string estimate_in_line(const std::string& line) {
  static const std::regex estimate(R"(^; estimated printing time \(normal mode\) = (.+)$)");
  std::smatch m;
  if (line.rfind("; estimated printing time (normal mode)", 0) != 0 ||
      !std::regex_match(line, m, estimate))
    return "";
  return m[1];
}

// Reads PrusaSlicer's "; filament used [mm] = 123.4" style footer lines into `result`.
void read_filament_line(const std::string& line, SliceResult& result) {
  const struct {
    const char* prefix;
    double SliceResult::*field;
  } keys[] = {{"; filament used [mm] = ", &SliceResult::filament_mm},
              {"; filament used [cm3] = ", &SliceResult::filament_cm3},
              {"; total filament used [g] = ", &SliceResult::filament_g}};
  for (const auto& key : keys)
    if (line.rfind(key.prefix, 0) == 0)
      result.*key.field =
          std::strtod(line.c_str() + std::char_traits<char>::length(key.prefix), nullptr);
}
}  // namespace

std::filesystem::path bundled_support_profile_path() {
  return std::filesystem::path(FLEXCAST_DATA_DIR) / "profiles" / "support_pla_marlin.ini";
}

double parse_prusaslicer_duration_s(const std::string& text) {
  static const std::regex part(R"((\d+)\s*([dhms]))");
  double total = 0;
  std::size_t matched = 0;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), part); it != std::sregex_iterator();
       ++it) {
    const double n = std::stod((*it)[1]);
    switch ((*it)[2].str()[0]) {
      case 'd':
        total += 86400 * n;
        break;
      case 'h':
        total += 3600 * n;
        break;
      case 'm':
        total += 60 * n;
        break;
      default:
        total += n;
    }
    matched += static_cast<std::size_t>(it->length());
  }
  std::string compact;
  for (char ch : text)
    if (ch != ' ') compact += ch;
  return matched > 0 && matched >= compact.size() ? total : -1;
}

std::string print_time_estimate(const std::filesystem::path& gcode) {
  std::ifstream in(gcode);
  for (std::string line; std::getline(in, line);)
    if (std::string text = estimate_in_line(line); !text.empty()) return text;
  return "";
}

SliceResult slice_with_prusaslicer(const std::filesystem::path& stl,
                                   const std::filesystem::path& gcode,
                                   const SliceOptions& options) {
  const std::filesystem::path profile =
      options.profile.empty() ? bundled_support_profile_path() : options.profile;
  if (!std::filesystem::exists(profile))
    throw IoError("slicer profile " + profile.string() + " does not exist");
  std::filesystem::path temporary = gcode;
  temporary += ".partial";
  const std::string command = options.executable + " --export-gcode --load " +
                              quoted(profile.string()) + " " + quoted(stl.string()) + " -o " +
                              quoted(temporary.string()) + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) throw IoError("cannot start " + options.executable);
  SliceResult result;
  char buffer[4096];
  for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0;)
    result.log.append(buffer, n);
  const int status = pclose(pipe);
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (code == 127)
    throw IoError(
        options.executable +
        " not found: install the Debian package prusa-slicer (tools/debian-packages.txt)");
  if (code != 0 || !std::filesystem::exists(temporary)) {
    std::filesystem::remove(temporary);
    throw IoError("prusa-slicer failed (exit " + std::to_string(code) + ") slicing " +
                  stl.string() + last_lines(result.log, 3));
  }
  std::ifstream in(temporary);
  for (std::string line; std::getline(in, line);) {
    ++result.gcode_lines;
    if (result.estimated_text.empty()) result.estimated_text = estimate_in_line(line);
    if (line.rfind("; ", 0) == 0) read_filament_line(line, result);
  }
  result.gcode_bytes = std::filesystem::file_size(temporary);
  result.estimated_print_s = parse_prusaslicer_duration_s(result.estimated_text);
  if (result.estimated_print_s < 0) {
    std::filesystem::remove(temporary);
    throw IoError("prusa-slicer wrote no readable print-time estimate into " + gcode.string() +
                  " ('" + result.estimated_text + "')");
  }
  std::error_code ec;
  std::filesystem::rename(temporary, gcode, ec);
  if (ec)
    throw IoError("cannot rename " + temporary.string() + " to " + gcode.string() + ": " +
                  ec.message());
  return result;
}

}  // namespace flexcast
