#include "planner/report/pdf_export.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <thread>
#include <vector>

extern char** environ;

namespace flexcast {
namespace {

std::string on_path(const std::string& name) {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "/usr/bin:/bin");
  for (std::string dir; std::getline(dirs, dir, ':');) {
    const std::filesystem::path candidate = std::filesystem::path(dir.empty() ? "." : dir) / name;
    if (::access(candidate.c_str(), X_OK) == 0) return candidate.string();
  }
  return "";
}

std::string last_line(const std::filesystem::path& log) {
  std::ifstream in(log);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  return last;
}

// Runs argv with stdout and stderr to `log`, in its own process group; the exit status, or -1
// after killing the group on timeout, or -2 if it could not start.
int run_bounded(const std::vector<std::string>& words, const std::filesystem::path& log,
                double timeout_s) {
  std::vector<char*> argv;
  for (const std::string& w : words) argv.push_back(const_cast<char*>(w.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawnattr_t attributes;
  posix_spawnattr_init(&attributes);
  posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETPGROUP);
  posix_spawnattr_setpgroup(&attributes, 0);
  pid_t pid = 0;
  const int spawned = posix_spawn(&pid, argv[0], &actions, &attributes, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attributes);
  if (spawned != 0) return -2;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  int status = 0;
  while (::waitpid(pid, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(-pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

}  // namespace

std::string find_chromium() {
  if (const char* chosen = std::getenv("FLEXCAST_CHROMIUM")) {
    const std::string c = chosen;
    return c == "none" ? "" : c;
  }
  for (const char* name : {"chromium", "chromium-browser", "google-chrome"})
    if (std::string found = on_path(name); !found.empty()) return found;
  return "";
}

PdfExportResult print_to_pdf(const std::filesystem::path& html, const std::filesystem::path& pdf,
                             const PdfExportOptions& options) {
  PdfExportResult result;
  std::error_code ec;
  std::filesystem::remove(pdf, ec);  // a PDF from an earlier plan would not match this page
  result.chromium = find_chromium();
  const std::string page = html.filename().string();
  if (result.chromium.empty()) {
    result.note = "no Chromium found (Debian package chromium), so " + pdf.filename().string() +
                  " was not made: print " + page + " from a browser (A4, no margins to add)";
    return result;
  }
  std::string scratch =
      (std::filesystem::temp_directory_path() / "flexcast-chromium-XXXXXX").string();
  if (!::mkdtemp(scratch.data())) {
    result.note = "cannot make a scratch folder for Chromium in " +
                  std::filesystem::temp_directory_path().string();
    return result;
  }
  const std::filesystem::path partial = pdf.string() + ".partial",
                              log = std::filesystem::path(scratch) / "chromium.log";
  const int code = run_bounded(
      {result.chromium, "--headless", "--no-sandbox", "--disable-gpu",
       "--disable-background-networking", "--no-pdf-header-footer", "--user-data-dir=" + scratch,
       "--print-to-pdf=" + partial.string(), "file://" + std::filesystem::absolute(html).string()},
      log, options.timeout_s);
  const std::string said = last_line(log);
  if (code == 0 && std::filesystem::file_size(partial, ec) > 0 && !ec) {
    std::filesystem::rename(partial, pdf);
    result.written = true;
  } else {
    std::filesystem::remove(partial, ec);
    result.note = result.chromium +
                  (code == -1 ? " did not finish within " +
                                    std::to_string(static_cast<int>(options.timeout_s)) + " s"
                   : code == -2 ? " could not be started"
                                : " failed (exit " + std::to_string(code) + ": " + said + ")") +
                  ", so " + pdf.filename().string() + " was not made: print " + page +
                  " from a browser";
  }
  std::filesystem::remove_all(scratch, ec);
  return result;
}

}  // namespace flexcast
