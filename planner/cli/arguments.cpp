#include "planner/cli/arguments.h"

#include <cmath>
#include <cstdlib>

#include "planner/errors.h"

namespace flexcast::cli {

void Arguments::parse(int argc, char** argv, int first) {
  for (int i = first; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") throw HelpRequested(declared());
  }
  for (int i = first; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg.size() > 2 && arg.rfind("--", 0) == 0) {
      std::string value;
      const std::size_t eq = arg.find('=');
      const bool inline_value = eq != std::string::npos;
      if (inline_value) {
        value = arg.substr(eq + 1);
        arg = arg.substr(0, eq);
      }
      if (flags_.count(arg)) {
        if (inline_value) throw UsageError(arg + " takes no value");
        given_flags_.insert(arg);
      } else if (valued_.count(arg)) {
        if (!inline_value) {
          if (i + 1 >= argc) throw UsageError(arg + " needs a value");
          value = argv[++i];
        }
        values_[arg] = value;
      } else {
        throw UsageError("unknown option " + arg);
      }
    } else if (arg.size() == 2 && arg[0] == '-' && arg[1] != '-') {
      const std::string name = arg;  // short options such as -o
      if (!valued_.count(name)) throw UsageError("unknown option " + name);
      if (i + 1 >= argc) throw UsageError(name + " needs a value");
      values_[name] = argv[++i];
    } else {
      positionals_.push_back(arg);
    }
  }
}

std::string Arguments::declared() const {
  std::string lines;
  for (const std::string& name : valued_) lines += "  " + name + " VALUE\n";
  for (const std::string& name : flags_) lines += "  " + name + "\n";
  return lines;
}

std::string Arguments::get(const std::string& name, const std::string& fallback) const {
  auto it = values_.find(name);
  return it == values_.end() ? fallback : it->second;
}

double Arguments::number(const std::string& name, double fallback) const {
  auto it = values_.find(name);
  if (it == values_.end()) return fallback;
  char* end = nullptr;
  const double value = std::strtod(it->second.c_str(), &end);
  if (it->second.empty() || *end != '\0' || !std::isfinite(value))
    throw UsageError(name + ": '" + it->second + "' is not a number");
  return value;
}

}  // namespace flexcast::cli
