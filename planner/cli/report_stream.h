#pragma once
// Where a stage writes its lines for people: the stage functions take a FILE* (stdout in the
// command-line tool, nullptr for a library caller that wants none) and write through `say`.

#include <cstdarg>
#include <cstdio>

namespace flexcast {

/// printf to `out`, or nothing when `out` is nullptr.
[[gnu::format(printf, 2, 3)]] inline void say(std::FILE* out, const char* format, ...) {
  if (!out) return;
  std::va_list args;
  va_start(args, format);
  std::vfprintf(out, format, args);
  va_end(args);
}

}  // namespace flexcast
