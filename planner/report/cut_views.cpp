#include "planner/report/cut_views.h"

#include <cmath>
#include <cstdio>

#include "planner/render/ray_cast_renderer.h"
#include "planner/report/svg_plot.h"

namespace flexcast {
namespace {

struct ViewSpec {
  const char* name;
  Eigen::Vector3d dir;  // looking along
  Eigen::Vector3d up;   // image up
};

const ViewSpec kViews[] = {{"front", {0, 1, 0}, {0, 0, 1}},
                           {"right", {-1, 0, 0}, {0, 0, 1}},
                           {"back", {0, -1, 0}, {0, 0, 1}},
                           {"left", {1, 0, 0}, {0, 0, 1}},
                           {"top", {0, 0, -1}, {0, 1, 0}}};

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

// Visible runs of one cut as SVG polylines, and where its label goes (the visible point
// nearest its middle by arc length); false when none of it is visible.
bool overlay_cut(const RenderedViews& r, const NumberedCut& cut,
                 const std::vector<Eigen::Vector3d>& pts, double tolerance_mm, std::string& lines,
                 Eigen::Vector2d& label) {
  double total = 0;
  for (std::size_t i = 1; i < pts.size(); ++i) total += (pts[i] - pts[i - 1]).norm();
  std::string run;
  double walked = 0, best = 1e300;
  bool any = false;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (i > 0) walked += (pts[i] - pts[i - 1]).norm();
    const bool seen = r.visible(0, pts[i], tolerance_mm);
    const Eigen::Vector3d q = r.cameras[0].project(pts[i]);
    if (seen) {
      if (!run.empty()) run.append(" ");
      run.append(num(q.x())).append(",").append(num(q.y()));
      if (std::abs(walked - total / 2) < best) {
        best = std::abs(walked - total / 2);
        label = q.head<2>();
        any = true;
      }
    }
    if ((!seen || i + 1 == pts.size()) && !run.empty()) {
      if (run.find(' ') != std::string::npos)
        lines += "<polyline points=\"" + run + "\" class=\"cut\" data-cut=\"" +
                 std::to_string(cut.number) + "\"/>\n";
      run.clear();
    }
  }
  return any;
}

}  // namespace

std::vector<CutView> write_cut_views(const std::filesystem::path& dir, const IndexedMesh& mesh_mm,
                                     const std::vector<Rgb>& face_colour,
                                     const std::vector<NumberedCut>& cuts,
                                     const CutViewOptions& options) {
  IndexedMesh posed = mesh_mm;
  for (Eigen::Vector3d& p : posed.positions) p = options.rotation * p;
  const double tolerance_mm = 0.01 * bounding_box(posed).size().norm();
  std::vector<CutView> out;
  for (const ViewSpec& spec : kViews) {
    RenderOptions ro;
    ro.view_width_px = ro.view_height_px = options.view_px;
    ro.view_directions = {spec.dir};
    ro.up = spec.up;
    ro.margin = 0.9;  // the bounding sphere is loose around most artefacts
    const RenderedViews r = render_views(posed, face_colour, ro);
    CutView view;
    view.name = spec.name;
    view.png_file = std::string("cuts_") + spec.name + ".png";
    write_png(r.image, dir / view.png_file);
    std::string lines, labels;
    for (const NumberedCut& cut : cuts) {
      std::vector<Eigen::Vector3d> pts;
      for (const Eigen::Vector3d& p : cut.points_mm) pts.push_back(options.rotation * p);
      Eigen::Vector2d at;
      if (!overlay_cut(r, cut, pts, tolerance_mm, lines, at)) continue;
      ++view.labelled;
      labels += "<g class=\"cut-number\"><circle cx=\"" + num(at.x()) + "\" cy=\"" + num(at.y()) +
                "\" r=\"10\"/><text x=\"" + num(at.x()) + "\" y=\"" + num(at.y() + 4) + "\">" +
                std::to_string(cut.number) + "</text></g>\n";
    }
    const std::string px = std::to_string(options.view_px);
    view.svg = "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"cut-view\" width=\"" + px +
               "\" height=\"" + px + "\" viewBox=\"0 0 " + px + " " + px +
               "\" font-family=\"sans-serif\">\n<style>.cut{fill:none;"
               "stroke:#0a9a2a;stroke-width:3;stroke-linejoin:round}.cut-number "
               "circle{fill:#0a6a20;stroke:#fff;"
               "stroke-width:1.5}.cut-number "
               "text{fill:#fff;font-size:12px;font-weight:bold;text-anchor:middle}"
               "</style>\n<image href=\"" +
               view.png_file + "\" x=\"0\" y=\"0\" width=\"" + px + "\" height=\"" + px + "\"/>\n" +
               lines + labels + "<text x=\"8\" y=\"20\" font-size=\"14\">" + xml_escape(view.name) +
               "</text>\n</svg>\n";
    out.push_back(view);
  }
  return out;
}

}  // namespace flexcast
