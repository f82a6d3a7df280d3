#pragma once
// The report's plots as SVG text, drawn by our own small writer: axes with tick values and
// titles (units in the titles), a labelled horizontal limit line, a marked point ("this
// layout"), and a vertical colour bar for the stretch heat maps. SVG keeps every word a
// browser can search, print sharply and a test can read; no plotting runtime is needed.

#include <string>
#include <vector>

#include <Eigen/Core>

namespace flexcast {

/// Tick values covering [lo, hi] at a "nice" step (1, 2 or 5 × 10^k), about `count` of them.
std::vector<double> nice_ticks(double lo, double hi, int count = 6);

/// Escapes text for XML/HTML (&, <, >, ").
std::string xml_escape(const std::string& text);

/// A line plot of one series.
struct LinePlot {
  std::string title;                    ///< above the plot
  std::string x_title;                  ///< x axis title, with its unit
  std::string y_title;                  ///< y axis title, with its unit
  std::vector<Eigen::Vector2d> points;  ///< the series, in order (non-finite y values are skipped)
  bool x_decreasing = false;            ///< x grows to the left (the cut length falls as cuts go)
  double limit_y = 0;                   ///< horizontal limit line at this y (0: none)
  std::string limit_label;              ///< text on the limit line
  int marked_point = -1;                ///< index of the point marked as the current one (-1: none)
  std::string marked_label;             ///< text next to the marked point
  int width_px = 720;                   ///< SVG width
  int height_px = 420;                  ///< SVG height
};

/// The SVG document of `plot` (no XML prolog, so it can be inlined in HTML).
std::string svg_line_plot(const LinePlot& plot);

/// A vertical colour bar of the stretch heat map (render/ray_cast_renderer.h stretch_colour).
struct StretchColourBar {
  double limit = 1.5;      ///< the feasibility limit (top of the gradient)
  double x_px = 0;         ///< left edge
  double y_px = 0;         ///< top edge
  double height_px = 300;  ///< length of the bar
  std::string title = "maximum principal stretch (1 = unstretched)";  ///< along the bar
};

/// SVG elements (no document) drawing the bar, its tick values, the limit and "over the limit".
std::string svg_stretch_colour_bar(const StretchColourBar& bar);

/// A heat map picture (a PNG in the job folder) with its colour bar, as one SVG document.
std::string svg_heat_map_figure(const std::string& png_href, int png_width_px, int png_height_px,
                                double limit, const std::string& caption);

}  // namespace flexcast
