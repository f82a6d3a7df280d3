#include "cell/api/api_token.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <fstream>

namespace flexcast::cell {

namespace {

std::filesystem::path from_env(const char* name) {
  const char* value = std::getenv(name);
  return value && *value ? std::filesystem::path(value) : std::filesystem::path();
}

std::string trim(std::string_view text) {
  const auto first = text.find_first_not_of(" \t\r\n");
  if (first == std::string_view::npos) return {};
  const auto last = text.find_last_not_of(" \t\r\n");
  return std::string(text.substr(first, last - first + 1));
}

/// Writes `token` to a new file `path` (O_EXCL, mode 0600); fails if the file exists.
void write_new_token_file(const std::filesystem::path& path, const std::string& token,
                          std::error_code& ec) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd < 0) {
    ec.assign(errno, std::generic_category());
    return;
  }
  const std::string line = token + "\n";
  const ssize_t written = ::write(fd, line.data(), line.size());
  if (written != static_cast<ssize_t>(line.size()) || ::fsync(fd) != 0) {
    ec.assign(written < 0 ? errno : EIO, std::generic_category());
    ::close(fd);
    ::unlink(path.c_str());
    return;
  }
  ::close(fd);
}

}  // namespace

std::filesystem::path default_state_dir() {
  if (auto dir = from_env("FLEXCAST_STATE_DIR"); !dir.empty()) return dir;
  return "/var/lib/flexcast";
}

std::filesystem::path token_path_in(const std::filesystem::path& state_dir) {
  return state_dir / "token";
}

std::string read_token_file(const std::filesystem::path& path, std::error_code& ec) {
  ec.clear();
  std::ifstream in(path);
  if (!in) {
    ec.assign(errno ? errno : ENOENT, std::generic_category());
    return {};
  }
  std::string line;
  std::getline(in, line);
  std::string token = trim(line);
  if (token.empty()) ec = std::make_error_code(std::errc::invalid_argument);
  return token;
}

std::string random_token(std::error_code& ec) {
  ec.clear();
  unsigned char bytes[32];
  std::ifstream random("/dev/urandom", std::ios::binary);
  if (!random.read(reinterpret_cast<char*>(bytes), sizeof bytes)) {
    ec = std::make_error_code(std::errc::io_error);
    return {};
  }
  static constexpr char kHex[] = "0123456789abcdef";
  std::string token;
  for (unsigned char b : bytes) {
    token += kHex[b >> 4];
    token += kHex[b & 15];
  }
  return token;
}

std::string load_or_create_token(const std::filesystem::path& configured_file,
                                 const std::filesystem::path& state_dir, std::error_code& ec) {
  ec.clear();
  if (!configured_file.empty()) return read_token_file(configured_file, ec);
  const std::filesystem::path path = token_path_in(state_dir);
  if (std::filesystem::exists(path, ec)) return read_token_file(path, ec);
  if (ec) return {};
  std::filesystem::create_directories(state_dir, ec);
  if (ec) return {};
  std::string token = random_token(ec);
  if (ec) return {};
  write_new_token_file(path, token, ec);
  if (ec == std::errc::file_exists) return read_token_file(path, ec);  // another celld won the race
  return ec ? std::string() : token;
}

bool tokens_equal(std::string_view presented, std::string_view expected) {
  if (expected.empty()) return false;
  unsigned char difference = presented.size() == expected.size() ? 0 : 1;
  for (std::size_t i = 0; i < presented.size(); ++i)
    difference |= static_cast<unsigned char>(presented[i] ^ expected[i % expected.size()]);
  return difference == 0;
}

}  // namespace flexcast::cell
