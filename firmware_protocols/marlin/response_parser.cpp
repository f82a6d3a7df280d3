#include "firmware_protocols/marlin/response_parser.h"

#include <cctype>
#include <charconv>
#include <cstdio>
#include <cstdlib>

namespace flexcast::marlin {
namespace {

bool starts_with(std::string_view text, std::string_view prefix) {
  return text.substr(0, prefix.size()) == prefix;
}

bool contains(std::string_view text, std::string_view part) {
  return text.find(part) != std::string_view::npos;
}

std::string_view trim(std::string_view text) {
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.front())))
    text.remove_prefix(1);
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back())))
    text.remove_suffix(1);
  return text;
}

// The first integer in text (after skipping anything that is not a digit or sign).
std::optional<long> first_integer(std::string_view text) {
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    const bool sign =
        c == '-' && i + 1 < text.size() && std::isdigit(static_cast<unsigned char>(text[i + 1]));
    if (std::isdigit(static_cast<unsigned char>(c)) || sign) {
      long value = 0;
      auto [ptr, ec] = std::from_chars(text.data() + i, text.data() + text.size(), value);
      if (ec == std::errc()) return value;
      return std::nullopt;
    }
  }
  return std::nullopt;
}

// Number right after `key` in text ("P15" → 15), only when key starts a word.
std::optional<long> word_value(std::string_view text, char key) {
  for (std::size_t i = 0; i + 1 < text.size(); ++i) {
    if (text[i] == key && (i == 0 || text[i - 1] == ' ')) {
      long value = 0;
      auto [ptr, ec] = std::from_chars(text.data() + i + 1, text.data() + text.size(), value);
      if (ec == std::errc() && ptr != text.data() + i + 1) return value;
    }
  }
  return std::nullopt;
}

bool parse_double(std::string_view text, std::size_t& pos, double& out) {
  while (pos < text.size() && text[pos] == ' ') ++pos;
  const char* begin = text.data() + pos;
  const char* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(begin, end, out);
  if (ec != std::errc() || ptr == begin) return false;
  pos = static_cast<std::size_t>(ptr - text.data());
  return true;
}

// "<key><cur> /<target>" starting at the key position; target optional.
bool parse_pair(std::string_view text, std::size_t key_end, double& current, double& target) {
  std::size_t pos = key_end;
  if (!parse_double(text, pos, current)) return false;
  target = 0;
  std::size_t probe = pos;
  while (probe < text.size() && text[probe] == ' ') ++probe;
  if (probe < text.size() && text[probe] == '/') {
    ++probe;
    double t = 0;
    if (parse_double(text, probe, t)) target = t;
  }
  return true;
}

// Position of "key" where key starts a word (line start or after a blank).
std::size_t find_word(std::string_view text, std::string_view key) {
  std::size_t from = 0;
  while (true) {
    const auto at = text.find(key, from);
    if (at == std::string_view::npos) return at;
    if (at == 0 || text[at - 1] == ' ') return at;
    from = at + 1;
  }
}

ErrorKind classify_error(std::string_view text) {
  if (contains(text, "checksum mismatch")) return ErrorKind::kChecksumMismatch;
  if (contains(text, "Line Number is not Last Line Number+1")) return ErrorKind::kWrongLineNumber;
  if (contains(text, "No Checksum with line number")) return ErrorKind::kNoChecksum;
  if (contains(text, "Thermal Runaway")) return ErrorKind::kThermalRunaway;
  if (contains(text, "Heating failed")) return ErrorKind::kHeatingFailed;
  if (contains(text, "MAXTEMP")) return ErrorKind::kMaxTemp;
  if (contains(text, "MINTEMP")) return ErrorKind::kMinTemp;
  if (contains(text, "kill() called")) return ErrorKind::kKilled;
  return ErrorKind::kOtherError;
}

}  // namespace

std::optional<TemperatureReport> parse_temperatures(std::string_view text) {
  TemperatureReport report;
  const auto t = find_word(text, "T:");
  if (t != std::string_view::npos) {
    report.has_hotend = parse_pair(text, t + 2, report.hotend_c, report.hotend_target_c);
  }
  const auto b = find_word(text, "B:");
  if (b != std::string_view::npos) {
    report.has_bed = parse_pair(text, b + 2, report.bed_c, report.bed_target_c);
  }
  if (!report.has_hotend && !report.has_bed) return std::nullopt;
  const auto power = [&](std::string_view key) -> std::optional<int> {
    const auto at = find_word(text, key);
    if (at == std::string_view::npos) return std::nullopt;
    int value = 0;
    const char* begin = text.data() + at + key.size();
    auto [ptr, ec] = std::from_chars(begin, text.data() + text.size(), value);
    if (ec != std::errc() || ptr == begin) return std::nullopt;
    return value;
  };
  report.hotend_power = power("@:");
  report.bed_power = power("B@:");
  report.heating_wait = find_word(text, "W:") != std::string_view::npos;
  return report;
}

std::string temperature_text(const TemperatureReport& report) {
  char text[160];
  std::snprintf(text, sizeof text, "T:%.2f /%.2f B:%.2f /%.2f @:%d B@:%d", report.hotend_c,
                report.hotend_target_c, report.bed_c, report.bed_target_c,
                report.hotend_power.value_or(0), report.bed_power.value_or(0));
  return text;
}

Response parse_response(std::string_view raw) {
  Response r;
  std::string_view line = trim(raw);
  r.text = std::string(line);

  if (line == "ok" || starts_with(line, "ok ")) {
    r.kind = ResponseKind::kOk;
    std::string_view rest = trim(line.substr(2));
    r.text = std::string(rest);
    r.temperature = parse_temperatures(rest);
    if (!r.temperature) {
      if (auto n = word_value(rest, 'N')) r.line_number = n;
      if (auto p = word_value(rest, 'P')) r.planner_free = static_cast<int>(*p);
      if (auto b = word_value(rest, 'B')) r.queue_free = static_cast<int>(*b);
    }
    return r;
  }
  std::string lower;
  lower.reserve(line.size());
  for (char c : line.substr(0, 7))
    lower += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (starts_with(lower, "resend") ||
      (starts_with(line, "rs") && (line.size() == 2 || line[2] == ' '))) {
    r.kind = ResponseKind::kResend;
    r.line_number = first_integer(line.substr(2));
    return r;
  }
  if (line == "start") {
    r.kind = ResponseKind::kStart;
    return r;
  }
  if (line == "wait") {
    r.kind = ResponseKind::kWait;
    return r;
  }
  std::string_view body = line;
  const bool echo = starts_with(body, "echo:");
  if (echo) body = trim(body.substr(5));
  if (starts_with(body, "busy:")) {
    r.kind = contains(body, "paused for user") ? ResponseKind::kPausedForUser : ResponseKind::kBusy;
    r.text = std::string(trim(body.substr(5)));
    return r;
  }
  if (echo) {
    constexpr std::string_view kUnknown = "Unknown command: \"";
    if (starts_with(body, kUnknown)) {
      r.kind = ResponseKind::kUnknownCommand;
      std::string_view what = body.substr(kUnknown.size());
      if (!what.empty() && what.back() == '"') what.remove_suffix(1);
      r.text = std::string(what);
      return r;
    }
    r.kind = ResponseKind::kEcho;
    r.text = std::string(body);
    return r;
  }
  if (starts_with(line, "Error:") || starts_with(line, "!!")) {
    r.kind = ResponseKind::kError;
    std::string_view text = trim(line.substr(starts_with(line, "!!") ? 2 : 6));
    r.text = std::string(text);
    r.error = classify_error(text);
    const auto last = text.find("Last Line:");
    if (last != std::string_view::npos) r.line_number = first_integer(text.substr(last + 10));
    return r;
  }
  if (auto temps = parse_temperatures(line); temps && temps->has_hotend) {
    r.kind = ResponseKind::kTemperature;
    r.temperature = temps;
    return r;
  }
  return r;
}

bool LineSplitter::push(std::string_view bytes) {
  if (start_ > 0 && start_ >= pending_.size() / 2) {
    pending_.erase(0, start_);
    start_ = 0;
  }
  pending_.append(bytes);
  return pending_.find('\n', start_) != std::string::npos;
}

std::optional<std::string> LineSplitter::next_line() {
  const auto eol = pending_.find('\n', start_);
  if (eol == std::string::npos) return std::nullopt;
  std::size_t end = eol;
  if (end > start_ && pending_[end - 1] == '\r') --end;
  std::string line = pending_.substr(start_, end - start_);
  start_ = eol + 1;
  return line;
}

}  // namespace flexcast::marlin
