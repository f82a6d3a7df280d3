#pragma once
// The label embossed on the support: a name in a 5 x 7 pixel font followed by an up-arrow
// ("this way up", the casting orientation), as a bitmap to raise from a flat face.

#include <string>
#include <vector>

namespace flexcast {

/// A monochrome bitmap, row 0 at the top.
struct LabelBitmap {
  int width = 0;             ///< pixels
  int height = 0;            ///< pixels
  std::vector<char> pixels;  ///< width * height, row-major, 1 = raised
  /// True if pixel (x, y) is set; false outside.
  bool at(int x, int y) const {
    return x >= 0 && y >= 0 && x < width && y < height && pixels[y * width + x];
  }
};

/// `text` (letters, digits, space, - . _; lower case shown as upper, others as '?') then an
/// up-arrow, one pixel column between glyphs.
LabelBitmap render_label(const std::string& text);

}  // namespace flexcast
