#include "planner/io/atomic_file.h"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <ostream>
#include <string>
#include <system_error>

#include "planner/errors.h"

namespace flexcast {

void write_file_atomically(const std::filesystem::path& path, std::string_view text) {
  write_file_atomically(path, [&](std::ostream& out) { out << text; });
}

void write_file_atomically(const std::filesystem::path& path,
                           const std::function<void(std::ostream&)>& write) {
  write_named_file_atomically(path, [&](const std::filesystem::path& temporary) {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) throw IoError(path.string() + ": cannot create: " + std::strerror(errno));
    write(out);
    out.close();
    if (!out) throw IoError(path.string() + ": cannot write: " + std::strerror(errno));
  });
}

void write_named_file_atomically(
    const std::filesystem::path& path,
    const std::function<void(const std::filesystem::path& temporary)>& write) {
  std::filesystem::path temporary = path;
  temporary += ".partial";
  try {
    write(temporary);
  } catch (...) {
    std::error_code ignored;
    std::filesystem::remove(temporary, ignored);
    throw;
  }
  std::error_code ec;
  std::filesystem::rename(temporary, path, ec);
  if (ec) {
    std::filesystem::remove(temporary);
    throw IoError(path.string() + ": cannot rename the finished file into place: " + ec.message());
  }
}

}  // namespace flexcast
