#pragma once
// Runs the real `cellsim` binary of this build tree in a fresh state directory and reads its
// endpoints.json and device logs, for the hardware-in-the-loop tests and benches.

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace flexcast::drivers::testing {

/// Path of the cellsim binary of this build.
inline std::string cellsim_binary() {
#ifdef FLEXCAST_BUILD_DIR
  return std::string(FLEXCAST_BUILD_DIR) + "/sim/cellsim";
#else
  return "cellsim";
#endif
}

/// One running cellsim.
class CellsimProcess {
 public:
  ~CellsimProcess() {
    stop();
    std::error_code ignored;
    if (!state_dir.empty()) std::filesystem::remove_all(state_dir, ignored);
  }

  /// Starts cellsim with `args` (besides --state-dir) and waits for endpoints.json.
  bool start(const std::vector<std::string>& args,
             std::chrono::milliseconds limit = std::chrono::seconds(10)) {
    char pattern[] = "/tmp/flexcast-hil-XXXXXX";
    const char* dir = mkdtemp(pattern);
    if (!dir) return false;
    state_dir = dir;
    std::vector<std::string> argv_text = {cellsim_binary(), "--state-dir", state_dir.string()};
    argv_text.insert(argv_text.end(), args.begin(), args.end());
    pid_ = fork();
    if (pid_ == 0) {
      std::vector<char*> argv;
      for (std::string& a : argv_text) argv.push_back(a.data());
      argv.push_back(nullptr);
      const std::string log = (state_dir / "cellsim.log").string();
      if (FILE* f = std::freopen(log.c_str(), "w", stderr)) (void)f;
      dup2(fileno(stderr), fileno(stdout));
      execv(argv[0], argv.data());
      _exit(127);
    }
    const auto deadline = std::chrono::steady_clock::now() + limit;
    const auto endpoints = state_dir / "endpoints.json";
    while (std::chrono::steady_clock::now() < deadline) {
      if (std::filesystem::exists(endpoints)) {
        std::ifstream in(endpoints);
        nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
        if (!j.is_discarded()) {
          printer_pty = j["printer"]["pty"].get<std::string>();
          printer_link = j["printer"]["link"].get<std::string>();
          dispenser_port = j["dispenser"]["tcp"]["port"].get<int>();
          dispenser_unit = j["dispenser"]["unit_id"].get<int>();
          tilt_port = j["tilt"]["tcp"]["port"].get<int>();
          tilt_unit = j["tilt"]["unit_id"].get<int>();
          if (j.contains("modbus_rtu"))
            modbus_rtu_link = j["modbus_rtu"]["link"].get<std::string>();
          time_scale = j.value("time_scale", 1.0);
          return true;
        }
      }
      int status = 0;
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return false;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return false;
  }

  /// Kills the simulator at once (a link cut as the host sees it).
  void kill_now() { signal_and_wait(SIGKILL); }
  /// Freezes the simulator (SIGSTOP): its devices stay connected but answer nothing.
  void freeze() {
    if (pid_ > 0) ::kill(pid_, SIGSTOP);
  }
  /// Lets a frozen simulator run again (SIGCONT).
  void thaw() {
    if (pid_ > 0) ::kill(pid_, SIGCONT);
  }
  /// Stops the simulator cleanly.
  void stop() { signal_and_wait(SIGTERM); }

  /// Lines of a log file in the state directory.
  std::vector<std::string> log_lines(const std::string& name) const {
    std::vector<std::string> lines;
    std::ifstream in(state_dir / name);
    std::string line;
    while (std::getline(in, line)) {
      if (!line.empty() && line.back() == '\r') line.pop_back();
      lines.push_back(line);
    }
    return lines;
  }
  /// What cellsim printed (stdout and stderr).
  std::string stderr_text() const {
    std::ifstream in(state_dir / "cellsim.log");
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }

  std::filesystem::path state_dir;  ///< the simulator's state directory
  std::string printer_pty;          ///< pty slave of the printer
  std::string printer_link;         ///< stable symlink to it
  int dispenser_port = 0;           ///< Modbus TCP port of the dispenser
  int dispenser_unit = 1;           ///< its unit id
  int tilt_port = 0;                ///< Modbus TCP port of the tilt table
  int tilt_unit = 2;                ///< its unit id
  std::string modbus_rtu_link;      ///< symlink to the pty of the shared RTU line (both devices)
  double time_scale = 1;            ///< device seconds per wall second

 private:
  void signal_and_wait(int sig) {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGCONT);  // a frozen simulator must be able to handle the signal
    ::kill(pid_, sig);
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
  }
  pid_t pid_ = -1;
};

}  // namespace flexcast::drivers::testing
