#include "planner/pipeline/plan_summary.h"

#include <cstdio>
#include <fstream>
#include <system_error>

#include "planner/supportgen/prusa_slicer.h"
#include "planner/text_format.h"

namespace flexcast {
namespace {

/// The files a technician takes from the job folder, in the order they are used.
constexpr const char* kJobFiles[] = {"flexmold.stl",  "flexmold.3mf", "support.stl",
                                     "support.gcode", "recipe.json",  "report.html"};

}  // namespace

std::string plan_summary(const std::filesystem::path& dir) {
  std::string out = "job folder " + dir.string() + ":\n";
  std::error_code ec;
  for (const char* name : kJobFiles) {
    const std::uintmax_t size = std::filesystem::file_size(dir / name, ec);
    if (ec) continue;
    std::string what;
    // A binary STL: an 84-byte header, then 50 bytes a triangle.
    if (std::string(name) == "flexmold.stl" && size >= 84)
      what = ", " + std::to_string((size - 84) / 50) + " triangles (print in TPU)";
    if (std::string(name) == "support.gcode")
      if (const std::string t = print_time_estimate(dir / name); !t.empty())
        what = ", prints in " + t;
    char line[200];
    std::snprintf(line, sizeof line, "  %-14s %9s%s\n", name, file_size_text(size).c_str(),
                  what.c_str());
    out += line;
  }
  std::uintmax_t total = 0;
  for (auto it = std::filesystem::recursive_directory_iterator(dir, ec);
       !ec && it != std::filesystem::recursive_directory_iterator(); it.increment(ec))
    if (it->is_regular_file(ec)) total += it->file_size(ec);
  out += "  the whole folder: " + file_size_text(total) + "\n";
  return out;
}

}  // namespace flexcast
