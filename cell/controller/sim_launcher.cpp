#include "cell/controller/sim_launcher.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <filesystem>
#include <sstream>
#include <thread>
#include <vector>

namespace flexcast::cell {
namespace {

// True when a cellsim holds DIR/cellsim.lock: it takes the lock (flock, exclusive) before it
// writes endpoints.json and holds it as long as it runs; the kernel drops it however it ends.
bool cellsim_holds_lock(const std::filesystem::path& dir) {
  const int fd = ::open((dir / "cellsim.lock").c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  const bool locked = ::flock(fd, LOCK_SH | LOCK_NB) != 0 && errno == EWOULDBLOCK;
  ::close(fd);  // closing releases a shared lock we may have taken
  return locked;
}

// A live cellsim has published its endpoints on DIR (endpoints.json is written by a rename).
bool live_cellsim(const std::filesystem::path& dir) {
  std::error_code ec;
  return std::filesystem::exists(dir / "endpoints.json", ec) && cellsim_holds_lock(dir);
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
  if (live_cellsim(dir)) return launch;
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
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) {
      launch.started = -1;
      launch.error =
          "cellsim exited (status " + std::to_string(WEXITSTATUS(status)) + "); see " + log;
      return launch;
    }
    if (live_cellsim(dir)) return launch;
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
