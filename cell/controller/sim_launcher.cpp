#include "controller/sim_launcher.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>
#include <vector>

namespace flexcast::cell {
namespace {

// The pid in endpoints.json when that process is alive and is a cellsim.
pid_t live_cellsim(const std::filesystem::path& endpoints) {
  std::ifstream in(endpoints);
  if (!in) return -1;
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.contains("pid") || !j["pid"].is_number_integer()) return -1;
  const pid_t pid = j["pid"].get<pid_t>();
  if (pid <= 0 || ::kill(pid, 0) != 0) return -1;
  std::ifstream cmdline("/proc/" + std::to_string(pid) + "/cmdline");
  std::stringstream text;
  text << cmdline.rdbuf();
  return text.str().find("cellsim") != std::string::npos ? pid : -1;
}

}  // namespace

std::string find_cellsim() {
  std::error_code ec;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    for (const auto& candidate :
         {self.parent_path().parent_path() / "sim" / "cellsim", self.parent_path() / "cellsim"}) {
      if (std::filesystem::exists(candidate)) return candidate.string();
    }
  }
  return "cellsim";
}

SimLaunch start_or_reuse_cellsim(const SimOptions& options) {
  SimLaunch launch;
  const std::filesystem::path dir(options.state_dir);
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  const std::filesystem::path endpoints = dir / "endpoints.json";
  launch.endpoints = endpoints.string();
  if (live_cellsim(endpoints) > 0) return launch;
  std::filesystem::remove(endpoints, ec);
  std::ostringstream scale, seed;
  scale << options.time_scale;
  seed << options.seed;
  std::vector<std::string> args = {options.cellsim, "--state-dir", dir.string(), "--time-scale",
                                   scale.str(),     "--seed",      seed.str()};
  if (!options.faults.empty()) {
    args.push_back("--faults");
    args.push_back(options.faults);
  }
  args.insert(args.end(), options.extra_args.begin(), options.extra_args.end());
  const std::string log = (dir / "cellsim.log").string();
  const pid_t pid = fork();
  if (pid < 0) return {launch.endpoints, -1, "cannot fork cellsim"};
  if (pid == 0) {
    setsid();  // its own session: a signal to celld's process group does not reach it
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    if (fd >= 0) {
      dup2(fd, STDOUT_FILENO);
      dup2(fd, STDERR_FILENO);
    }
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    execvp(argv[0], argv.data());
    _exit(127);
  }
  launch.started = pid;
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::milliseconds(static_cast<long>(options.wait_s * 1000));
  while (std::chrono::steady_clock::now() < deadline) {
    if (live_cellsim(endpoints) == pid) return launch;
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) {
      launch.started = -1;
      launch.error =
          "cellsim exited (status " + std::to_string(WEXITSTATUS(status)) + "); see " + log;
      return launch;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  stop_cellsim(pid);
  launch.started = -1;
  launch.error = "cellsim did not write " + endpoints.string() + " in time; see " + log;
  return launch;
}

void stop_cellsim(pid_t pid) {
  if (pid <= 0) return;
  ::kill(pid, SIGTERM);
  int status = 0;
  waitpid(pid, &status, 0);
}

}  // namespace flexcast::cell
