#pragma once
// A small command-line parser shared by the flexmold subcommands: positionals, `--name value`
// options and `--flag`s, each declared up front; anything undeclared is a UsageError naming it.

#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace flexcast::cli {

/// Thrown by `Arguments::parse` for `--help` or `-h`: what carries the declared options, one line
/// each; the tool prints its usage line and them, and exits 0.
class HelpRequested : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Declared options and the parsed command line of one subcommand.
class Arguments {
 public:
  /// Declares an option that takes a value (e.g. "--units").
  Arguments& option(const std::string& name) {
    valued_.insert(name);
    return *this;
  }
  /// Declares a flag without value (e.g. "--json").
  Arguments& flag(const std::string& name) {
    flags_.insert(name);
    return *this;
  }
  /// Parses argv[first..argc); throws UsageError for an unknown option or a missing value, and
  /// HelpRequested when `--help` or `-h` is among them.
  void parse(int argc, char** argv, int first);

  /// Positional arguments in order.
  const std::vector<std::string>& positionals() const { return positionals_; }
  /// True if the flag was given.
  bool has(const std::string& name) const { return given_flags_.count(name) > 0; }
  /// Value of an option, or `fallback` when absent.
  std::string get(const std::string& name, const std::string& fallback) const;
  /// Value of an option as a number, or `fallback`; UsageError if it is not a finite number.
  double number(const std::string& name, double fallback) const;
  /// The declared options, one per line ("  --units VALUE", "  --json").
  std::string declared() const;

 private:
  std::set<std::string> valued_, flags_, given_flags_;
  std::map<std::string, std::string> values_;
  std::vector<std::string> positionals_;
};

}  // namespace flexcast::cli
