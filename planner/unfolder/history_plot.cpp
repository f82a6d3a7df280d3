#include "planner/unfolder/history_plot.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "planner/errors.h"
#include "planner/io/atomic_file.h"
#include "planner/render/ray_cast_renderer.h"

namespace flexcast {
namespace {

/// A plain canvas with lines and dots; y grows downwards.
class Canvas {
 public:
  Canvas(int width, int height)
      : image_{width, height, std::vector<std::uint8_t>(3 * width * height, 255)} {}
  void pixel(int x, int y, Rgb c) {
    if (x < 0 || y < 0 || x >= image_.width_px || y >= image_.height_px) return;
    std::memcpy(&image_.rgb[3 * (static_cast<std::size_t>(y) * image_.width_px + x)], c.data(), 3);
  }
  void line(double x0, double y0, double x1, double y1, Rgb c, int thickness = 1) {
    const int steps = static_cast<int>(std::max(std::fabs(x1 - x0), std::fabs(y1 - y0))) + 1;
    for (int i = 0; i <= steps; ++i) {
      const double t = static_cast<double>(i) / steps;
      const int x = static_cast<int>(std::lround(x0 + t * (x1 - x0))),
                y = static_cast<int>(std::lround(y0 + t * (y1 - y0)));
      for (int dx = -(thickness / 2); dx <= thickness / 2; ++dx)
        for (int dy = -(thickness / 2); dy <= thickness / 2; ++dy) pixel(x + dx, y + dy, c);
    }
  }
  const RgbImage& image() const { return image_; }

 private:
  RgbImage image_;
};

}  // namespace

void write_history_csv(const std::vector<UnfoldStep>& history, const std::filesystem::path& path) {
  write_file_atomically(path, [&](std::ostream& out) {
    out << "step,total_cut_length_mm,max_stretch,pieces,evaluations\n";
    char row[160];
    for (const UnfoldStep& s : history) {
      std::snprintf(row, sizeof row, "%zu,%.3f,%.6f,%zu,%zu\n", s.step, s.total_cut_length_mm,
                    s.max_stretch, s.pieces, s.evaluations);
      out << row;
    }
  });
}

void write_history_plot(const std::vector<UnfoldStep>& history, double limit,
                        const std::filesystem::path& path) {
  constexpr int kWidth = 800, kHeight = 500, kMargin = 50;
  Canvas canvas(kWidth, kHeight);
  double max_length = 1, min_stretch = 1, max_stretch = limit;
  for (const UnfoldStep& s : history) {
    max_length = std::max(max_length, s.total_cut_length_mm);
    if (std::isfinite(s.max_stretch)) max_stretch = std::max(max_stretch, s.max_stretch);
  }
  max_stretch = min_stretch + 1.1 * (max_stretch - min_stretch);
  // Cut length on x (longest at the left, as the greedy loop shortens it), stretch on y.
  auto x_of = [&](double length) {
    return kMargin + (1.0 - length / max_length) * (kWidth - 2 * kMargin);
  };
  auto y_of = [&](double stretch) {
    return kHeight - kMargin -
           (stretch - min_stretch) / (max_stretch - min_stretch) * (kHeight - 2 * kMargin);
  };
  const Rgb axis{0, 0, 0}, grid{225, 225, 225}, limit_colour{220, 30, 30}, curve{20, 90, 200};
  for (int k = 0; k <= 10; ++k) {
    const double x = kMargin + k * (kWidth - 2 * kMargin) / 10.0,
                 y = kMargin + k * (kHeight - 2 * kMargin) / 10.0;
    canvas.line(x, kMargin, x, kHeight - kMargin, grid);
    canvas.line(kMargin, y, kWidth - kMargin, y, grid);
  }
  canvas.line(kMargin, kHeight - kMargin, kWidth - kMargin, kHeight - kMargin, axis, 2);
  canvas.line(kMargin, kMargin, kMargin, kHeight - kMargin, axis, 2);
  canvas.line(kMargin, y_of(limit), kWidth - kMargin, y_of(limit), limit_colour, 2);
  for (std::size_t i = 0; i + 1 < history.size(); ++i)
    canvas.line(x_of(history[i].total_cut_length_mm), y_of(history[i].max_stretch),
                x_of(history[i + 1].total_cut_length_mm), y_of(history[i + 1].max_stretch), curve,
                3);
  for (const UnfoldStep& s : history) {
    const double x = x_of(s.total_cut_length_mm), y = y_of(s.max_stretch);
    canvas.line(x - 3, y, x + 3, y, curve, 3);
  }
  write_png(canvas.image(), path);
}

}  // namespace flexcast
