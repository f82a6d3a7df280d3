#include "firmware_protocols/marlin/line_framing.h"

#include <charconv>
#include <cstdlib>

namespace flexcast::marlin {
namespace {

std::string_view trim(std::string_view text) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t' || text.front() == '\r')) {
    text.remove_prefix(1);
  }
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t' || text.back() == '\r' ||
                           text.back() == '\n')) {
    text.remove_suffix(1);
  }
  return text;
}

// strtol-like: optional sign then digits; nullopt when no digit follows.
std::optional<long> leading_long(std::string_view text) {
  long value = 0;
  const char* begin = text.data();
  const char* end = text.data() + text.size();
  if (begin != end && *begin == '+') ++begin;
  auto [ptr, ec] = std::from_chars(begin, end, value);
  if (ec != std::errc() || ptr == begin) return std::nullopt;
  return value;
}

}  // namespace

std::uint8_t checksum(std::string_view text) {
  std::uint8_t sum = 0;
  for (char c : text) sum ^= static_cast<std::uint8_t>(c);
  return sum;
}

std::string strip_comment(std::string_view line) {
  const auto semicolon = line.find(';');
  if (semicolon != std::string_view::npos) line = line.substr(0, semicolon);
  return std::string(trim(line));
}

std::string frame_line(long line_number, std::string_view command) {
  std::string framed;
  framed.reserve(command.size() + 16);
  framed += 'N';
  framed += std::to_string(line_number);
  framed += ' ';
  framed.append(command);
  const unsigned sum = checksum(framed);
  framed += '*';
  framed += std::to_string(sum);
  return framed;
}

ReceivedLine parse_received_line(std::string_view raw) {
  ReceivedLine result;
  std::string_view line = trim(raw);
  std::string_view body = line;
  const auto star = line.rfind('*');
  if (star != std::string_view::npos) {
    body = line.substr(0, star);
    if (auto sum = leading_long(line.substr(star + 1))) {
      result.checksum = static_cast<int>(*sum);
      result.checksum_ok = *sum == checksum(body);
    }
  }
  std::string_view command = body;
  if (!body.empty() && body.front() == 'N') {
    std::size_t i = 1;
    while (i < body.size() &&
           (body[i] == '-' || body[i] == '+' || (body[i] >= '0' && body[i] <= '9')))
      ++i;
    // Like Marlin's strtol: an N without digits still makes a numbered line, number 0.
    result.line_number = leading_long(body.substr(1, i - 1)).value_or(0);
    command = body.substr(i);
  }
  command = trim(command);
  result.command = std::string(command);
  result.is_m110 = command.rfind("M110", 0) == 0 &&
                   (command.size() == 4 || command[4] == ' ' || command[4] == 'N');
  if (result.is_m110 && result.line_number) {  // only a numbered line is renumbered on arrival
    const auto n = command.find('N', 4);
    if (n != std::string_view::npos) {
      if (auto value = leading_long(command.substr(n + 1))) result.line_number = value;
    }
  }
  return result;
}

LineCheck check_received_line(const ReceivedLine& line, long last_line_number) {
  if (!line.line_number) return LineCheck::kAccepted;
  if (!line.is_m110 && *line.line_number != last_line_number + 1) {
    return LineCheck::kWrongLineNumber;
  }
  if (!line.checksum) return LineCheck::kNoChecksum;
  if (!line.checksum_ok) return LineCheck::kChecksumMismatch;
  return LineCheck::kAccepted;
}

std::string_view line_error_text(LineCheck check) {
  switch (check) {
    case LineCheck::kWrongLineNumber:
      return "Line Number is not Last Line Number+1, Last Line: ";
    case LineCheck::kChecksumMismatch:
      return "checksum mismatch, Last Line: ";
    case LineCheck::kNoChecksum:
      return "No Checksum with line number, Last Line: ";
    case LineCheck::kAccepted:
      break;
  }
  return "";
}

}  // namespace flexcast::marlin
