#pragma once
// A pseudo-terminal spliced between celld and cellsim's printer, so a test can pull the
// printer's cable alone: the other devices (and cellsim) never notice.
//
//   celld ─ link_path (symlink) ─ pty slave │ master ─ relay thread ─ device_path (cellsim)
//   cut():     the master is closed, so celld's reads end (hang-up), as when USB is unplugged;
//              the relay keeps cellsim's side open, and cellsim goes on as a printer does
//   restore(): a fresh pty at the same link path, as when the cable is plugged in again

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>
#include <utility>

namespace flexcast::cell::testing {

/// Forwards bytes between a pty it owns and a device path until cut.
class PtyRelay {
 public:
  PtyRelay() = default;
  PtyRelay(const PtyRelay&) = delete;
  PtyRelay& operator=(const PtyRelay&) = delete;
  ~PtyRelay() {
    cut();
    if (device_fd_ >= 0) ::close(device_fd_);
  }
  /// Opens `device_path` (cellsim's printer, as a host would) and a new pty linked at
  /// `link_path`; false when either cannot be opened.
  bool start(const std::string& device_path, const std::string& link_path) {
    device_fd_ = ::open(device_path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    if (device_fd_ < 0 || !make_raw(device_fd_)) return false;
    link_path_ = link_path;
    return restore();
  }
  /// Pulls the cable: celld's side hangs up.
  void cut() {
    running_ = false;
    if (thread_.joinable()) thread_.join();
    for (int* fd : {&master_fd_, &slave_fd_})
      if (*fd >= 0) ::close(std::exchange(*fd, -1));
  }
  /// Plugs it in again: a fresh pty at the same link path.
  bool restore() {
    cut();
    master_fd_ = ::posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    if (master_fd_ < 0 || ::grantpt(master_fd_) != 0 || ::unlockpt(master_fd_) != 0) return false;
    const char* slave = ::ptsname(master_fd_);
    if (!slave) return false;
    // Held open so the pty lives while celld reconnects; raw, as a USB serial port is.
    slave_fd_ = ::open(slave, O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    if (slave_fd_ < 0 || !make_raw(slave_fd_)) return false;
    std::error_code ignored;
    std::filesystem::remove(link_path_, ignored);
    std::filesystem::create_symlink(slave, link_path_, ignored);
    if (ignored) return false;
    running_ = true;
    thread_ = std::thread([this] { forward(); });
    return true;
  }

 private:
  static bool make_raw(int fd) {
    termios settings{};
    if (::tcgetattr(fd, &settings) != 0) return false;
    ::cfmakeraw(&settings);
    return ::tcsetattr(fd, TCSANOW, &settings) == 0;
  }
  // Copies what is readable on `from` to `to`, waiting while `to` is full (not past a cut).
  void pass(int from, int to) {
    char buffer[4096];
    const ssize_t n = ::read(from, buffer, sizeof buffer);
    for (ssize_t done = 0; n > 0 && done < n && running_;) {
      const ssize_t w = ::write(to, buffer + done, n - done);
      if (w < 0 && errno != EAGAIN) return;  // the other side is gone
      if (w <= 0) {
        pollfd out{to, POLLOUT, 0};
        ::poll(&out, 1, 10);
        continue;
      }
      done += w;
    }
  }
  void forward() {
    while (running_) {
      pollfd fds[2] = {{master_fd_, POLLIN, 0}, {device_fd_, POLLIN, 0}};
      if (::poll(fds, 2, 20) <= 0) continue;
      if (fds[0].revents & POLLIN) pass(master_fd_, device_fd_);
      if (fds[1].revents & POLLIN) pass(device_fd_, master_fd_);
    }
  }

  std::string link_path_;
  int device_fd_ = -1;
  int master_fd_ = -1;
  int slave_fd_ = -1;
  std::atomic<bool> running_{false};
  std::thread thread_;
};

}  // namespace flexcast::cell::testing
