#include "sim/fault_spec.h"

#include <charconv>
#include <cmath>
#include <functional>
#include <map>

namespace flexcast::sim {
namespace {

bool parse_number(std::string_view text, double& out) {
  auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
  return ec == std::errc() && ptr == text.data() + text.size() && std::isfinite(out);
}

}  // namespace

FaultParseResult parse_fault_spec(std::string_view spec) {
  FaultParseResult result;
  FaultSpec& f = result.faults;
  enum class Kind { kProbability, kCount, kNonNegative };
  struct Key {
    Kind kind;
    std::function<void(double)> set;
  };
  const std::map<std::string_view, Key> keys = {
      {"printer.corrupt",
       {Kind::kProbability, [&](double v) { f.printer.corrupt_probability = v; }}},
      {"printer.corrupt_reply",
       {Kind::kProbability, [&](double v) { f.printer.corrupt_reply_probability = v; }}},
      {"printer.drop_ok",
       {Kind::kProbability, [&](double v) { f.printer.drop_ok_probability = v; }}},
      {"printer.reset_at_line",
       {Kind::kCount, [&](double v) { f.printer.reset_at_line = std::lround(v); }}},
      {"printer.thermal_runaway_at_s",
       {Kind::kNonNegative, [&](double v) { f.printer.thermal_runaway_at_s = v; }}},
      {"dispenser.drop_response",
       {Kind::kProbability, [&](double v) { f.dispenser.drop_response_probability = v; }}},
      {"dispenser.stall_at_shot",
       {Kind::kCount, [&](double v) { f.dispenser.stall_at_shot = std::lround(v); }}},
      {"dispenser.ratio_error_at_shot",
       {Kind::kCount, [&](double v) { f.dispenser.ratio_error_at_shot = std::lround(v); }}},
      {"dispenser.reservoir_a_ml",
       {Kind::kNonNegative, [&](double v) { f.dispenser.reservoir_a_ml = v; }}},
      {"dispenser.reservoir_b_ml",
       {Kind::kNonNegative, [&](double v) { f.dispenser.reservoir_b_ml = v; }}},
      {"tilt.fault_at_move",
       {Kind::kCount, [&](double v) { f.tilt.fault_at_move = std::lround(v); }}},
      {"tilt.drop_response",
       {Kind::kProbability, [&](double v) { f.tilt.drop_response_probability = v; }}},
  };
  std::string known;
  for (const auto& [name, key] : keys) known += (known.empty() ? "" : ", ") + std::string(name);

  while (!spec.empty()) {
    const auto comma = spec.find(',');
    std::string_view item = spec.substr(0, comma);
    spec = comma == std::string_view::npos ? std::string_view() : spec.substr(comma + 1);
    if (item.empty()) continue;
    const auto eq = item.find('=');
    if (eq == std::string_view::npos) {
      result.error =
          "fault '" + std::string(item) + "' has no '=value' (e.g. printer.corrupt=0.01)";
      return result;
    }
    const std::string_view name = item.substr(0, eq);
    const std::string_view value_text = item.substr(eq + 1);
    const auto key = keys.find(name);
    if (key == keys.end()) {
      result.error = "unknown fault key '" + std::string(name) + "'; known keys: " + known;
      return result;
    }
    double value = 0;
    if (!parse_number(value_text, value)) {
      result.error =
          "fault " + std::string(name) + ": '" + std::string(value_text) + "' is not a number";
      return result;
    }
    const Kind kind = key->second.kind;
    if (kind == Kind::kProbability && (value < 0 || value > 1)) {
      result.error = "fault " + std::string(name) + " is a probability in [0,1], got " +
                     std::string(value_text);
      return result;
    }
    if (kind == Kind::kCount && (value < 1 || value != std::floor(value))) {
      result.error =
          "fault " + std::string(name) + " is a whole number >= 1, got " + std::string(value_text);
      return result;
    }
    if (kind == Kind::kNonNegative && value < 0) {
      result.error = "fault " + std::string(name) + " must be >= 0, got " + std::string(value_text);
      return result;
    }
    key->second.set(value);
  }
  return result;
}

std::uint64_t device_seed(std::uint64_t seed, std::string_view device) {
  std::uint64_t h = 1469598103934665603ull;  // FNV-1a of the device name, mixed with the seed
  for (char c : device) h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ull;
  return h ^ (seed * 0x9E3779B97F4A7C15ull);
}

}  // namespace flexcast::sim
