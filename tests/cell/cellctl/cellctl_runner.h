#pragma once
// Runs the cellctl binary of this build and collects what it printed and its exit code.

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace flexcast::cell::testing {

/// What one cellctl run printed and returned.
struct CellctlRun {
  int exit_code = -1;  ///< the process's exit code (-1: it did not exit)
  std::string out;     ///< stdout
  std::string err;     ///< stderr
};

/// A file's text ("" when unreadable).
inline std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

/// Runs `env cellctl args` (a shell command line), its output kept in files under `scratch`.
inline CellctlRun run_cellctl(const std::filesystem::path& scratch, const std::string& args,
                              const std::string& env = "") {
  const std::string command = env + " " FLEXCAST_BUILD_DIR "/cell/cellctl/cellctl " + args + " >" +
                              (scratch / "cellctl.out").string() + " 2>" +
                              (scratch / "cellctl.err").string();
  const int status = std::system(command.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(scratch / "cellctl.out"),
          slurp(scratch / "cellctl.err")};
}

}  // namespace flexcast::cell::testing
