#pragma once
// flexmold's command lines on CLI11: each subcommand declares its options on a CLI::App bound to
// the fields of its stage's options struct, so that `--help` shows the library's own defaults and
// units, and parses through here, so that every refusal reads alike and exits 1 (UsageError).

#include <CLI/CLI.hpp>
#include <memory>
#include <stdexcept>
#include <string>

namespace flexcast::cli {

/// Thrown by `parse_command_line` for `--help` or `-h`: what() is the command's help; the tool
/// prints it on stdout and exits 0.
class HelpRequested : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A subcommand's app, named "flexmold NAME" (its usage line), described by `summary`; an option
/// given twice takes the last value; the footer points to docs/planner.md.
std::unique_ptr<CLI::App> command_app(const std::string& name, const std::string& summary);

/// The usage line CLI11 makes for `app` ("usage: flexmold NAME [OPTIONS] MESH"), without a newline.
std::string usage_line(const CLI::App& app);

/// Parses argv[first..argc) into `app`. `--help` or `-h` anywhere throws HelpRequested carrying
/// the app's help (nothing else is parsed); anything refused throws UsageError naming the option:
/// "unknown option --colour", "--gap-mm needs a value", "--voxel-mm must be >= 0 mm, got -1",
/// "MESH is required" (with the usage line), "unexpected argument 'b.obj'".
void parse_command_line(CLI::App& app, int argc, char** argv, int first);

/// Accepts a finite number; the message otherwise is "must be a number, got 'TEXT'".
CLI::Validator finite_number();

/// Accepts a finite number above `bound` (at or above it when `inclusive`); `unit` follows the
/// bound in the message, e.g. number_above(0, false, " mm") says "must be > 0 mm, got -1".
CLI::Validator number_above(double bound, bool inclusive, const std::string& unit);

/// Accepts a whole number at least `minimum`; `note` follows it in the message ("(0: all cores)").
CLI::Validator whole_number(int minimum, const std::string& note = "");

/// Adds a number option bound to `field` (the options struct's default, shown by --help), whose
/// value `unit` names in the help ("MM", "DEG"), refused unless a finite number.
template <typename T>
CLI::Option* add_number(CLI::App& app, const char* flag, T& field, const char* unit,
                        const char* help) {
  return app.add_option(flag, field, help)
      ->type_name(unit)
      ->capture_default_str()
      ->check(finite_number());
}

/// Adds a number option as add_number does, refused unless above `bound` (at or above it when
/// `inclusive`; `bound_unit` follows the bound in the message, as number_above takes them).
template <typename T>
CLI::Option* add_number_above(CLI::App& app, const char* flag, T& field, const char* unit,
                              const char* help, double bound, bool inclusive,
                              const std::string& bound_unit) {
  return app.add_option(flag, field, help)
      ->type_name(unit)
      ->capture_default_str()
      ->check(number_above(bound, inclusive, bound_unit));
}

/// Adds a whole-number option bound to `field` (its default shown by --help), named `unit` in the
/// help ("N"), refused unless a whole number at least `minimum` (`note` as whole_number takes it).
template <typename T>
CLI::Option* add_whole_number(CLI::App& app, const char* flag, T& field, const char* unit,
                              const char* help, int minimum, const std::string& note = "") {
  return app.add_option(flag, field, help)
      ->type_name(unit)
      ->capture_default_str()
      ->check(whole_number(minimum, note));
}

/// Adds the required input file `name` (upper case, as --help and the usage line show it).
template <typename T>
CLI::Option* add_input(CLI::App& app, const char* name, T& field, const char* help) {
  return app.add_option(name, field, help)->type_name("")->required();
}

/// Adds the required output `-o`, shown in --help as `example` ("patches.ply").
template <typename T>
CLI::Option* add_output(CLI::App& app, T& field, const char* example, const char* help) {
  return app.add_option("-o", field, help)->type_name(example)->required();
}

/// Adds the mesh's `--units` (its text into `units`; a non-empty default is shown) and
/// `--size-mm` (> 0 mm, into `size_mm`), as every command that reads a scan takes them.
void add_mesh_scale(CLI::App& app, std::string& units, double& size_mm, const char* units_help);

}  // namespace flexcast::cli
