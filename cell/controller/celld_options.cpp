#include "cell/controller/celld_options.h"

#include <CLI/CLI.hpp>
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

namespace {

constexpr const char* kExitCodes =
    "Exit codes: 0 stopped by SIGINT/SIGTERM, 1 usage or configuration error, 2 the cell could "
    "not start (state directory, cellsim, devices, journal, token, listening socket).";

// The flags whose text celld converts itself, so that its messages name the flag and the value.
struct NumberTexts {
  std::string time_scale = "1";
  std::string seed = "1";
  std::string auto_operator;
};

// celld's flags on `app`; the numbers land in `texts`, the rest in `o`.
void add_celld_flags(CLI::App& app, CelldOptions& o, NumberTexts& texts) {
  app.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  app.allow_extras();  // reported as "unknown argument" below
  app.add_option("--config", o.config_path, "the cell's TOML configuration (docs/cell.md)")
      ->type_name("FILE");
  app.add_flag("--sim", o.sim, "start cellsim on --state-dir, or reuse the one running there");
  app.add_option("--endpoints", o.endpoints_path, "attach to a running cellsim's endpoints.json")
      ->type_name("FILE");
  app.add_option("--state-dir", o.state_dir,
                 "journal, token and cellsim state (overrides the configuration's state_dir)")
      ->type_name("DIR");
  app.add_option("--listen", o.listen, "the operator API's address (overrides the configuration)")
      ->type_name("HOST:PORT");
  app.add_option("--time-scale", texts.time_scale,
                 "with --sim: device seconds per wall second, > 0")
      ->type_name("K")
      ->capture_default_str();
  app.add_option("--faults", o.faults, "with --sim: cellsim's fault spec (sim/README.md)")
      ->type_name("SPEC");
  app.add_option("--seed", texts.seed, "with --sim: cellsim's random seed, a whole number")
      ->type_name("N")
      ->capture_default_str();
  app.add_option("--auto-operator", texts.auto_operator,
                 "with --sim or --endpoints: answer prompts after S cell seconds (>= 0), marking "
                 "the fraction FAULTY (0 <= f < 1, default 0) of demolded replicas faulty")
      ->type_name("S[,FAULTY]");
}

// The numbers' texts converted into `o`; "" or what is wrong.
std::string convert_numbers(const NumberTexts& texts, CelldOptions& o) {
  if (!parse_double(texts.time_scale, o.time_scale) || !(o.time_scale > 0))
    return "--time-scale needs a positive number, got '" + texts.time_scale + "'";
  const auto [ptr, ec] =
      std::from_chars(texts.seed.data(), texts.seed.data() + texts.seed.size(), o.seed);
  if (ec != std::errc() || ptr != texts.seed.data() + texts.seed.size())
    return "--seed needs a whole number, got '" + texts.seed + "'";
  if (!texts.auto_operator.empty()) {
    AutoOperator a;
    if (std::string e = parse_auto_operator(texts.auto_operator, a); !e.empty()) return e;
    o.auto_operator = a;
  }
  return "";
}

// The combinations celld refuses; "" when the options make sense together.
std::string check_combination(const CelldOptions& o) {
  if (o.sim && !o.endpoints_path.empty()) return "--sim and --endpoints exclude each other";
  if (o.sim && o.state_dir.empty()) return "--sim needs --state-dir DIR";
  if (o.config_path.empty() && !o.sim && o.endpoints_path.empty())
    return "give --config FILE, --sim or --endpoints FILE";
  if (o.auto_operator && !o.sim && o.endpoints_path.empty())
    return "--auto-operator works with --sim or --endpoints only";
  if ((!o.faults.empty() || o.time_scale != 1) && !o.sim)
    return "--faults and --time-scale need --sim (cellsim takes them)";
  return "";
}

// CLI11's parse error in celld's words: "option --config needs a value".
std::string usage_error(const CLI::ParseError& e) {
  const std::string what = e.what();
  if (dynamic_cast<const CLI::ArgumentMismatch*>(&e) != nullptr) {
    return "option " + what.substr(0, what.find(':')) + " needs a value";
  }
  return what;
}

}  // namespace

std::string celld_help() {
  CelldOptions o;
  NumberTexts texts;
  CLI::App app{"celld: the FlexCast workcell daemon (batches, devices, journal, operator API)",
               "celld"};
  app.footer(std::string(celld_usage()) + "\n" + kExitCodes);
  add_celld_flags(app, o, texts);
  return app.help();
}

CelldOptionsParse parse_celld_options(int argc, char** argv) {
  CelldOptionsParse result;
  CelldOptions& o = result.options;
  NumberTexts texts;
  CLI::App app{"celld"};
  add_celld_flags(app, o, texts);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    o.help = true;
    return result;
  } catch (const CLI::ParseError& e) {
    return {o, usage_error(e)};
  }
  if (!app.remaining().empty()) return {o, "unknown argument '" + app.remaining().front() + "'"};
  if (std::string e = convert_numbers(texts, o); !e.empty()) return {o, e};
  if (std::string e = check_combination(o); !e.empty()) return {o, e};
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
