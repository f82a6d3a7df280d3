#include "planner/report/svg_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "planner/render/ray_cast_renderer.h"
#include "planner/text_format.h"

namespace flexcast {
namespace {

// Decimals a tick label needs at this step.
int tick_digits(const std::vector<double>& ticks) {
  if (ticks.size() < 2) return 2;
  const double step = ticks[1] - ticks[0];
  return std::clamp(static_cast<int>(std::ceil(-std::log10(step) - 1e-9)), 0, 6);
}

std::string colour_text(const Rgb& c) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", c[0], c[1], c[2]);
  return buf;
}

std::string text(double x, double y, const std::string& body, const std::string& attributes = "") {
  return "<text x=\"" + fixed_number(x, 1) + "\" y=\"" + fixed_number(y, 1) + "\" " + attributes +
         ">" + xml_escape(body) + "</text>\n";
}

std::string line(double x0, double y0, double x1, double y1, const std::string& attributes) {
  return "<line x1=\"" + fixed_number(x0, 1) + "\" y1=\"" + fixed_number(y0, 1) + "\" x2=\"" +
         fixed_number(x1, 1) + "\" y2=\"" + fixed_number(y1, 1) + "\" " + attributes + "/>\n";
}

// Data range to pixels on one axis.
struct Axis {
  double lo = 0, hi = 1, px_lo = 0, px_hi = 1;
  double operator()(double v) const { return px_lo + (v - lo) / (hi - lo) * (px_hi - px_lo); }
};

void widen(double& lo, double& hi) {
  if (!(hi > lo)) {
    const double pad = std::max(std::abs(lo) * 0.05, 1e-3);
    lo -= pad, hi += pad;
  }
}

struct Frame {
  double left = 80, right = 24, top = 40, bottom = 58;
};

std::string axes(const LinePlot& p, const Axis& x, const Axis& y, const std::vector<double>& xt,
                 const std::vector<double>& yt, const Frame& f) {
  std::string s;
  const int xd = tick_digits(xt), yd = tick_digits(yt);
  for (double v : xt) {
    s += line(x(v), y.px_lo, x(v), y.px_hi, "stroke=\"#e4e4e4\"");
    s += text(x(v), y.px_lo + 18, fixed_number(v, xd), "text-anchor=\"middle\" class=\"tick\"");
  }
  for (double v : yt) {
    s += line(f.left, y(v), p.width_px - f.right, y(v), "stroke=\"#e4e4e4\"");
    s += text(f.left - 6, y(v) + 4, fixed_number(v, yd), "text-anchor=\"end\" class=\"tick\"");
  }
  s += line(f.left, y.px_lo, p.width_px - f.right, y.px_lo, "stroke=\"#222\" stroke-width=\"1.5\"");
  s += line(f.left, y.px_lo, f.left, y.px_hi, "stroke=\"#222\" stroke-width=\"1.5\"");
  s += text(0.5 * (f.left + p.width_px - f.right), p.height_px - 12, p.x_title,
            "text-anchor=\"middle\" class=\"axis-title\"");
  const double mid_y = 0.5 * (y.px_lo + y.px_hi);
  s += text(18, mid_y, p.y_title,
            "text-anchor=\"middle\" class=\"axis-title\" transform=\"rotate(-90 18 " +
                fixed_number(mid_y, 1) + ")\"");
  s += text(f.left, 22, p.title, "class=\"plot-title\"");
  return s;
}

std::string series(const LinePlot& p, const Axis& x, const Axis& y) {
  std::string path, dots;
  for (const Eigen::Vector2d& q : p.points) {
    if (!std::isfinite(q.y()) || !std::isfinite(q.x())) continue;
    path +=
        (path.empty() ? "M" : " L") + fixed_number(x(q.x()), 1) + " " + fixed_number(y(q.y()), 1);
    dots += "<circle cx=\"" + fixed_number(x(q.x()), 1) + "\" cy=\"" + fixed_number(y(q.y()), 1) +
            "\" r=\"2.5\" fill=\"#1a5ac8\"/>\n";
  }
  return "<path d=\"" + path +
         "\" fill=\"none\" stroke=\"#1a5ac8\" stroke-width=\"2\" class=\"series\"/>\n" + dots;
}

std::string marks(const LinePlot& p, const Axis& x, const Axis& y, const Frame& f) {
  std::string s;
  if (p.limit_y > 0) {
    s += line(f.left, y(p.limit_y), p.width_px - f.right, y(p.limit_y),
              "stroke=\"#d21e1e\" stroke-width=\"2\" stroke-dasharray=\"8 4\" class=\"limit\"");
    s += text(p.width_px - f.right - 4, y(p.limit_y) - 6, p.limit_label,
              "text-anchor=\"end\" fill=\"#d21e1e\" class=\"limit-label\"");
  }
  if (p.marked_point >= 0 && p.marked_point < static_cast<int>(p.points.size()) &&
      std::isfinite(p.points[p.marked_point].y())) {
    const double cx = x(p.points[p.marked_point].x()), cy = y(p.points[p.marked_point].y());
    s += "<circle cx=\"" + fixed_number(cx, 1) + "\" cy=\"" + fixed_number(cy, 1) +
         "\" r=\"7\" fill=\"none\" stroke=\"#0a8a2a\" stroke-width=\"3\" class=\"marked\"/>\n";
    const bool left = cx > 0.6 * p.width_px;
    s += text(left ? cx - 12 : cx + 12, cy + 20, p.marked_label,
              std::string("text-anchor=\"") + (left ? "end" : "start") +
                  "\" fill=\"#0a6a20\" class=\"marked-label\"");
  }
  return s;
}

}  // namespace

std::vector<double> nice_ticks(double lo, double hi, int count) {
  widen(lo, hi);
  const double raw = (hi - lo) / std::max(1, count - 1);
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / magnitude;  // in [1, 10): round to 1, 2, 5 or 10 (Heckbert's nice numbers)
  const double step = (f < 1.5 ? 1.0 : f < 3 ? 2.0 : f < 7 ? 5.0 : 10.0) * magnitude;
  std::vector<double> ticks;
  for (double v = std::ceil(lo / step - 1e-9) * step; v <= hi + 1e-9 * step; v += step)
    ticks.push_back(std::abs(v) < 1e-12 * step ? 0.0 : v);
  return ticks;
}

std::string xml_escape(const std::string& body) {
  std::string out;
  for (char c : body) {
    if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else if (c == '&')
      out += "&amp;";
    else if (c == '"')
      out += "&quot;";
    else
      out += c;
  }
  return out;
}

std::string svg_line_plot(const LinePlot& p) {
  double x_lo = 0, x_hi = 1, y_lo = 1, y_hi = p.limit_y > 0 ? p.limit_y : 1;
  bool first = true;
  for (const Eigen::Vector2d& q : p.points) {
    if (!std::isfinite(q.x()) || !std::isfinite(q.y())) continue;
    x_lo = first ? q.x() : std::min(x_lo, q.x()), x_hi = first ? q.x() : std::max(x_hi, q.x());
    y_lo = std::min(y_lo, q.y()), y_hi = std::max(y_hi, q.y());
    first = false;
  }
  widen(x_lo, x_hi);
  widen(y_lo, y_hi);
  const std::vector<double> xt = nice_ticks(x_lo, x_hi, 8),
                            yt = nice_ticks(y_lo, y_lo + 1.08 * (y_hi - y_lo), 6);
  const Frame f;
  Axis x{std::min(xt.front(), x_lo), std::max(xt.back(), x_hi), f.left, p.width_px - f.right};
  if (p.x_decreasing) std::swap(x.px_lo, x.px_hi);
  const Axis y{std::min(yt.front(), y_lo), std::max(yt.back(), y_hi), p.height_px - f.bottom,
               f.top};
  std::string body = axes(p, x, y, xt, yt, f) + series(p, x, y) + marks(p, x, y, f);
  return "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"plot\" width=\"" +
         std::to_string(p.width_px) + "\" height=\"" + std::to_string(p.height_px) +
         "\" viewBox=\"0 0 " + std::to_string(p.width_px) + " " + std::to_string(p.height_px) +
         "\" font-family=\"sans-serif\" font-size=\"12\">\n<style>.axis-title{font-size:13px}"
         ".plot-title{font-size:14px;font-weight:bold}</style>\n" +
         body + "</svg>\n";
}

std::string svg_stretch_colour_bar(const StretchColourBar& bar) {
  const double width = 18, over = 0.12 * bar.height_px, gradient = bar.height_px - over;
  const double top = bar.y_px + over;
  auto y_of = [&](double stretch) {
    return top + gradient * (1 - (stretch - 1) / (bar.limit - 1));
  };
  static int serial = 0;
  const std::string id = "stretch-gradient-" + std::to_string(++serial);
  std::string s = "<g class=\"colour-bar\">\n<defs><linearGradient id=\"" + id +
                  "\" x1=\"0\" y1=\"1\" x2=\"0\" y2=\"0\">";
  for (int k = 0; k <= 8; ++k)
    s += "<stop offset=\"" + fixed_number(k / 8.0, 3) + "\" stop-color=\"" +
         colour_text(stretch_colour(1 + (bar.limit - 1) * k / 8.0, bar.limit)) + "\"/>";
  s += "</linearGradient></defs>\n";
  s += "<rect x=\"" + fixed_number(bar.x_px, 1) + "\" y=\"" + fixed_number(top, 1) + "\" width=\"" +
       fixed_number(width, 1) + "\" height=\"" + fixed_number(gradient, 1) + "\" fill=\"url(#" +
       id + ")\" stroke=\"#444\"/>\n";
  s += "<rect x=\"" + fixed_number(bar.x_px, 1) + "\" y=\"" + fixed_number(bar.y_px, 1) +
       "\" width=\"" + fixed_number(width, 1) + "\" height=\"" + fixed_number(over - 2, 1) +
       "\" fill=\"" + colour_text(stretch_colour(bar.limit + 1, bar.limit)) +
       "\" stroke=\"#444\"/>\n";
  s += text(bar.x_px + width + 6, bar.y_px + over / 2 + 4, "over the limit", "class=\"tick\"");
  const std::vector<double> ticks = nice_ticks(1, bar.limit, 5);
  const int digits = std::max(2, tick_digits(ticks));
  for (double v : ticks) {
    if (v > bar.limit - 1e-9 * bar.limit) continue;
    s += line(bar.x_px + width, y_of(v), bar.x_px + width + 4, y_of(v), "stroke=\"#444\"");
    s += text(bar.x_px + width + 6, y_of(v) + 4, fixed_number(v, digits), "class=\"tick\"");
  }
  s += line(bar.x_px - 4, y_of(bar.limit), bar.x_px + width + 4, y_of(bar.limit),
            "stroke=\"#d21e1e\" stroke-width=\"2\" class=\"limit\"");
  s += text(bar.x_px + width + 6, y_of(bar.limit) + 4, "limit " + fixed_number(bar.limit, 2),
            "fill=\"#d21e1e\" class=\"limit-label\"");
  const double mid = top + gradient / 2, tx = bar.x_px - 10;
  s += text(tx, mid, bar.title,
            "text-anchor=\"middle\" class=\"axis-title\" transform=\"rotate(-90 " +
                fixed_number(tx, 1) + " " + fixed_number(mid, 1) + ")\"");
  return s + "</g>\n";
}

std::string svg_heat_map_figure(const std::string& png_href, int png_width_px, int png_height_px,
                                double limit, const std::string& caption) {
  const int bar_space = 150, caption_space = caption.empty() ? 0 : 22;
  const int width = png_width_px + bar_space, height = std::max(png_height_px, 260) + caption_space;
  StretchColourBar bar;
  bar.limit = limit;
  bar.x_px = png_width_px + 40;
  bar.y_px = caption_space + 10;
  bar.height_px = std::max(png_height_px, 260) - 30;
  std::string s =
      "<svg xmlns=\"http://www.w3.org/2000/svg\" xmlns:xlink=\"http://www.w3.org/1999/xlink\" "
      "class=\"heat-map\" width=\"" +
      std::to_string(width) + "\" height=\"" + std::to_string(height) + "\" viewBox=\"0 0 " +
      std::to_string(width) + " " + std::to_string(height) +
      "\" font-family=\"sans-serif\" font-size=\"12\">\n";
  if (!caption.empty()) s += text(4, 15, caption, "class=\"plot-title\" font-weight=\"bold\"");
  s += "<image href=\"" + xml_escape(png_href) + "\" xlink:href=\"" + xml_escape(png_href) +
       "\" x=\"0\" y=\"" + std::to_string(caption_space) + "\" width=\"" +
       std::to_string(png_width_px) + "\" height=\"" + std::to_string(png_height_px) + "\"/>\n";
  return s + svg_stretch_colour_bar(bar) + "</svg>\n";
}

}  // namespace flexcast
