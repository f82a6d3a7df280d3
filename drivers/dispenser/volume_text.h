#pragma once
// How FlexCast writes a volume in the messages of the dispenser driver and of the cell (errors,
// events, the journal): one decimal, "ml".

#include <cstdio>
#include <string>

namespace flexcast::drivers {

/// A volume in millilitres as text, "12.5 ml".
inline std::string ml_text(double ml) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f ml", ml);
  return text;
}

}  // namespace flexcast::drivers
