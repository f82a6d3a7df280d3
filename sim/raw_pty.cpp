#include "sim/raw_pty.h"

#include <fcntl.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <filesystem>

namespace flexcast::sim {
namespace {

std::error_code last_error() {
  return {errno, std::system_category()};
}

}  // namespace

std::error_code open_raw_pty(RawPty& pty, const std::string& link_path) {
  pty.master_fd = ::posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK);
  if (pty.master_fd < 0 || ::grantpt(pty.master_fd) != 0 || ::unlockpt(pty.master_fd) != 0)
    return last_error();
  const char* name = ::ptsname(pty.master_fd);
  if (!name) return last_error();
  pty.path = name;
  pty.slave_fd = ::open(name, O_RDWR | O_NOCTTY);
  if (pty.slave_fd < 0) return last_error();
  termios raw{};
  if (::tcgetattr(pty.slave_fd, &raw) != 0) return last_error();
  ::cfmakeraw(&raw);
  if (::tcsetattr(pty.slave_fd, TCSANOW, &raw) != 0) return last_error();
  if (!link_path.empty()) {
    std::error_code ec;
    std::filesystem::remove(link_path, ec);
    std::filesystem::create_symlink(pty.path, link_path, ec);
    if (ec) return ec;
  }
  return {};
}

}  // namespace flexcast::sim
