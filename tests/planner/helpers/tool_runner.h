#pragma once
// Runs the built `flexmold` tool as a user would, capturing its exit code, stdout and stderr.

#include <filesystem>
#include <string>

namespace flexcast::testing {

/// What one run of a tool printed and returned.
struct ToolRun {
  int exit_code = -1;  ///< the process exit code (-1 if it did not exit normally)
  std::string out;     ///< standard output
  std::string err;     ///< standard error
};

/// Runs `build/planner/flexmold ARGS` (shell words) with a 600 s timeout; scratch files go in
/// `dir`.
ToolRun run_flexmold(const std::string& args, const std::filesystem::path& dir);

/// The whole content of a text file ("" if it cannot be read).
std::string slurp(const std::filesystem::path& path);

}  // namespace flexcast::testing
