#pragma once
// Runs the real celld binary of this build (attached to a test's cellsim with --endpoints) and
// talks to it over its HTTP API with cellctl's client, for the crash and end-to-end tests.

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "cell/cellctl/api_client.h"

namespace flexcast::cell::testing {

/// One celld process.
class CelldProcess {
 public:
  ~CelldProcess() { stop(); }

  /// Starts `celld args...` with stdout and stderr in `log`; waits for its API port.
  bool start(const std::vector<std::string>& args, const std::filesystem::path& log,
             std::chrono::milliseconds limit = std::chrono::seconds(15)) {
    std::vector<std::string> argv_text = {std::string(FLEXCAST_BUILD_DIR) + "/cell/celld"};
    argv_text.insert(argv_text.end(), args.begin(), args.end());
    log_ = log;
    pid_ = fork();
    if (pid_ == 0) {
      std::vector<char*> argv;
      for (std::string& a : argv_text) argv.push_back(a.data());
      argv.push_back(nullptr);
      if (FILE* f = std::freopen(log.c_str(), "w", stdout)) (void)f;
      dup2(fileno(stdout), fileno(stderr));
      execv(argv[0], argv.data());
      _exit(127);
    }
    const auto deadline = std::chrono::steady_clock::now() + limit;
    while (std::chrono::steady_clock::now() < deadline) {
      std::ifstream in(log);
      std::string line;
      while (std::getline(in, line)) {
        const nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
        if (!j.is_discarded() && j.value("type", "") == "celld") {
          port_ = j.value("port", 0);
          token_state_dir_ = j.value("state_dir", "");
          return port_ > 0;
        }
      }
      int status = 0;
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return false;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
  }

  /// SIGKILL, as a crash or power cut looks to the devices.
  void kill_now() { signal_and_wait(SIGKILL); }
  /// SIGTERM and wait.
  void stop() { signal_and_wait(SIGTERM); }

  /// A client of this celld's API (token from its state directory).
  ApiClient client() const {
    ClientOptions options;
    options.url = "http://127.0.0.1:" + std::to_string(port_);
    std::ifstream in(std::filesystem::path(token_state_dir_) / "token");
    std::getline(in, options.token);
    options.timeout = std::chrono::milliseconds(5000);
    return ApiClient(options);
  }
  /// GET /api/status as JSON (null when there is no reply).
  nlohmann::json status() const {
    const ClientReply reply = client().get("/api/status");
    if (reply.failure != ClientFailure::kNone || reply.http_status != 200) return nullptr;
    return nlohmann::json::parse(reply.body, nullptr, false);
  }
  /// Waits until status() satisfies `done` (bounded); returns the last status.
  template <typename Predicate>
  nlohmann::json wait_status(Predicate done, std::chrono::milliseconds limit) const {
    const auto deadline = std::chrono::steady_clock::now() + limit;
    nlohmann::json s;
    while (std::chrono::steady_clock::now() < deadline) {
      s = status();
      if (s.is_object() && done(s)) return s;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return s;
  }
  /// POSTs a command; returns the HTTP status (0 without a reply).
  int command(const std::string& name) const {
    const ClientReply reply = client().post("/api/commands/" + name, "{}");
    return reply.failure == ClientFailure::kNone ? reply.http_status : 0;
  }
  /// The log written so far.
  std::string log_text() const {
    std::ifstream in(log_);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }

 private:
  void signal_and_wait(int sig) {
    if (pid_ <= 0) return;
    ::kill(pid_, sig);
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
  }
  pid_t pid_ = -1;
  int port_ = 0;
  std::string token_state_dir_;
  std::filesystem::path log_;
};

}  // namespace flexcast::cell::testing
