#pragma once
// How the cell writes a volume in its messages and journal: one decimal, "ml" (as everywhere in
// FlexCast's output).

#include <cstdio>
#include <string>

namespace flexcast::cell {

/// "12.5 ml".
inline std::string ml_text(double ml) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f ml", ml);
  return text;
}

}  // namespace flexcast::cell
