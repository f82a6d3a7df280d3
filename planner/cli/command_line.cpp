#include "planner/cli/command_line.h"

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "planner/errors.h"
#include "planner/text_format.h"

namespace flexcast::cli {
namespace {

// The number `text` spells, when it is one and finite.
bool read_finite(const std::string& text, double& value) {
  char* end = nullptr;
  value = std::strtod(text.c_str(), &end);
  return !text.empty() && *end == '\0' && std::isfinite(value);
}

// CLI11's "NAME: WHAT" as "NAME WHAT": the validators below say "must be ...".
std::string joined(const std::string& what) {
  const std::size_t colon = what.find(": ");
  return colon == std::string::npos ? what : what.substr(0, colon) + " " + what.substr(colon + 2);
}

// CLI11's formatter with flexmold's labels ("usage:") and a column wide enough for the flags.
std::shared_ptr<CLI::Formatter> flexmold_formatter() {
  auto formatter = std::make_shared<CLI::Formatter>();
  formatter->label("Usage", "usage");
  formatter->column_width(34);
  return formatter;
}

}  // namespace

std::unique_ptr<CLI::App> command_app(const std::string& name, const std::string& summary) {
  auto app = std::make_unique<CLI::App>(summary, "flexmold " + name);
  app->option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  app->allow_extras();  // reported as "unknown option" by parse_command_line
  app->formatter(flexmold_formatter());
  app->footer("Every option, its unit and default, and the exit codes: docs/planner.md");
  return app;
}

std::string usage_line(const CLI::App& app) {
  std::string line = flexmold_formatter()->make_usage(&app, app.get_name());
  while (!line.empty() && (line.back() == '\n' || line.back() == ' ')) line.pop_back();
  return line;
}

void parse_command_line(CLI::App& app, int argc, char** argv, int first) {
  std::vector<std::string> reversed;  // CLI11 takes the arguments last first
  for (int i = argc - 1; i >= first; --i) {
    if (!std::strcmp(argv[i], "--help") || !std::strcmp(argv[i], "-h"))
      throw HelpRequested(app.help());
    reversed.emplace_back(argv[i]);
  }
  try {
    app.parse(reversed);
  } catch (const CLI::ArgumentMismatch& e) {
    const std::string what = e.what();
    throw UsageError(what.substr(0, what.find(':')) + " needs a value");
  } catch (const CLI::RequiredError& e) {
    throw UsageError(std::string(e.what()) + "\n" + usage_line(app));
  } catch (const CLI::ParseError& e) {
    throw UsageError(joined(e.what()));
  }
  for (const std::string& extra : app.remaining())
    if (extra.size() > 1 && extra[0] == '-') throw UsageError("unknown option " + extra);
  if (!app.remaining().empty())
    throw UsageError("unexpected argument '" + app.remaining().front() + "'\n" + usage_line(app));
}

void add_mesh_scale(CLI::App& app, std::string& units, double& size_mm, const char* units_help) {
  app.add_option("--units", units, units_help)->type_name("UNIT")->capture_default_str();
  app.add_option("--size-mm", size_mm, "scale the largest dimension to this many mm")
      ->type_name("MM")
      ->check(number_above(0, false, " mm"));
}

CLI::Validator finite_number() {
  return CLI::Validator(
      [](std::string& text) {
        double value = 0;
        return read_finite(text, value) ? std::string() : "must be a number, got '" + text + "'";
      },
      "");
}

CLI::Validator number_above(double bound, bool inclusive, const std::string& unit) {
  return CLI::Validator(
      [bound, inclusive, unit](std::string& text) {
        double value = 0;
        const bool ok = read_finite(text, value) && (inclusive ? value >= bound : value > bound);
        return ok ? std::string()
                  : std::string("must be ") + (inclusive ? ">= " : "> ") + format_number(bound, 6) +
                        unit + ", got " + text;
      },
      "");
}

CLI::Validator whole_number(int minimum, const std::string& note) {
  return CLI::Validator(
      [minimum, note](std::string& text) {
        double value = 0;
        const bool ok = read_finite(text, value) && value >= minimum && value == std::floor(value);
        return ok ? std::string()
                  : "must be a whole number >= " + std::to_string(minimum) + note + ", got " + text;
      },
      "");
}

}  // namespace flexcast::cli
