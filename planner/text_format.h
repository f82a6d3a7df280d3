#pragma once
// Numbers in messages: short, and never through a conversion that can overflow.

#include <cstdint>
#include <cstdio>
#include <string>

namespace flexcast {

/// `v` with `significant` digits in printf's %g style ("1.5", "4.444e+21", "nan").
inline std::string format_number(double v, int significant = 4) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", significant, v);
  return buf;
}

/// `v` with `digits` digits after the point, in printf's %f style ("2.50", "120").
inline std::string fixed_number(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

/// A file size in decimal units, as upload limits are written: "300 B", "81.2 KB", "146.0 MB",
/// "1.20 GB".
inline std::string file_size_text(std::uintmax_t bytes) {
  char buf[32];
  if (bytes < 1000)
    std::snprintf(buf, sizeof buf, "%ju B", bytes);
  else if (bytes < 1000 * 1000)
    std::snprintf(buf, sizeof buf, "%.1f KB", bytes / 1e3);
  else if (bytes < 1000ull * 1000 * 1000)
    std::snprintf(buf, sizeof buf, "%.1f MB", bytes / 1e6);
  else
    std::snprintf(buf, sizeof buf, "%.2f GB", bytes / 1e9);
  return buf;
}

}  // namespace flexcast
