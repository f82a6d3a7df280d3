#include "controller/celld_options.h"

#include <charconv>
#include <cmath>
#include <filesystem>

namespace flexcast::cell {
namespace {

bool parse_double(const std::string& text, double& out) {
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
  return ec == std::errc() && ptr == text.data() + text.size() && std::isfinite(out);
}

std::string parse_auto_operator(const std::string& text, AutoOperator& out) {
  const auto comma = text.find(',');
  if (!parse_double(text.substr(0, comma), out.delay_s) || out.delay_s < 0)
    return "--auto-operator S[,FAULTY]: S must be seconds >= 0, got '" + text + "'";
  if (comma != std::string::npos && (!parse_double(text.substr(comma + 1), out.faulty_fraction) ||
                                     out.faulty_fraction < 0 || out.faulty_fraction >= 1)) {
    return "--auto-operator S,FAULTY: FAULTY must be a fraction 0 <= f < 1, got '" + text + "'";
  }
  return "";
}

}  // namespace

const char* celld_usage() {
  return "usage: celld --config cell.toml [--state-dir DIR] [--listen HOST:PORT]\n"
         "       celld --sim --state-dir DIR [--time-scale K] [--faults SPEC] [--seed N]\n"
         "             [--auto-operator S[,FAULTY]] [--listen HOST:PORT]\n"
         "       celld --endpoints DIR/endpoints.json [--state-dir DIR] [--auto-operator "
         "S[,FAULTY]]\n"
         "       celld --version\n";
}

CelldOptionsParse parse_celld_options(int argc, char** argv) {
  CelldOptionsParse result;
  CelldOptions& o = result.options;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&](std::string& out) {
      if (i + 1 >= argc) return false;
      out = argv[++i];
      return true;
    };
    std::string text;
    if (arg == "--help" || arg == "-h") {
      o.help = true;
    } else if (arg == "--sim") {
      o.sim = true;
    } else if (arg == "--config" || arg == "--endpoints" || arg == "--state-dir" ||
               arg == "--listen" || arg == "--faults" || arg == "--time-scale" ||
               arg == "--auto-operator" || arg == "--seed") {
      if (!value(text)) return {o, "option " + arg + " needs a value"};
      if (arg == "--config") o.config_path = text;
      if (arg == "--endpoints") o.endpoints_path = text;
      if (arg == "--state-dir") o.state_dir = text;
      if (arg == "--listen") o.listen = text;
      if (arg == "--faults") o.faults = text;
      if (arg == "--time-scale" && (!parse_double(text, o.time_scale) || !(o.time_scale > 0)))
        return {o, "--time-scale needs a positive number, got '" + text + "'"};
      if (arg == "--seed") {
        const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), o.seed);
        if (ec != std::errc() || ptr != text.data() + text.size())
          return {o, "--seed needs a whole number, got '" + text + "'"};
      }
      if (arg == "--auto-operator") {
        AutoOperator a;
        if (const std::string e = parse_auto_operator(text, a); !e.empty()) return {o, e};
        o.auto_operator = a;
      }
    } else {
      return {o, "unknown argument '" + arg + "'"};
    }
  }
  if (o.help) return result;
  if (o.sim && !o.endpoints_path.empty()) return {o, "--sim and --endpoints exclude each other"};
  if (o.sim && o.state_dir.empty()) return {o, "--sim needs --state-dir DIR"};
  if (o.config_path.empty() && !o.sim && o.endpoints_path.empty())
    return {o, "give --config FILE, --sim or --endpoints FILE"};
  if (o.auto_operator && !o.sim && o.endpoints_path.empty())
    return {o, "--auto-operator works with --sim or --endpoints only"};
  if ((!o.faults.empty() || o.time_scale != 1) && !o.sim)
    return {o, "--faults and --time-scale need --sim (cellsim takes them)"};
  return result;
}

std::string build_cell_config(const CelldOptions& options, CellConfig& config) {
  if (!options.config_path.empty()) {
    // The devices come from cellsim with --sim/--endpoints: a config without them is fine then.
    const bool simulated = options.sim || !options.endpoints_path.empty();
    ConfigResult read = read_cell_config(options.config_path, !simulated);
    if (!read.error.empty()) return read.error;
    config = read.config;
  }
  if (!options.state_dir.empty()) {
    config.state_dir = options.state_dir;
  } else if (!options.endpoints_path.empty() && options.config_path.empty()) {
    const std::filesystem::path parent =
        std::filesystem::path(options.endpoints_path).parent_path();
    config.state_dir = (parent.empty() ? std::filesystem::path(".") : parent).string();
  }
  if (!options.listen.empty()) config.listen = options.listen;
  return "";
}

}  // namespace flexcast::cell
