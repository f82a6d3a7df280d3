#include "planner/report/viewer_scene.h"

#include <cstdio>

#include "planner/errors.h"
#include "planner/io/atomic_file.h"
#include "planner/report/svg_plot.h"
#include "planner/report/viewer_mesh.h"

namespace flexcast {

extern const char* const kViewerJs;

namespace {

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}

// "x,y,z" appended to `out` (strings joined with append: GCC 12 warns falsely on "" + string).
void append_xyz(std::string& out, const Eigen::Vector3d& p) {
  out.append(num(p.x())).append(",").append(num(p.y())).append(",").append(num(p.z()));
}

std::string point(const Eigen::Vector3d& p) {
  std::string out = "[";
  append_xyz(out, p);
  return out.append("]");
}

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) out += (c == '"' || c == '\\') ? std::string("\\") + c : std::string(1, c);
  return out + "\"";
}

std::string layer_json(const ViewerLayer& layer, const IndexedMesh& shown) {
  std::string positions, indices;
  positions.reserve(shown.positions.size() * 24);
  for (const Eigen::Vector3d& p : shown.positions) {
    if (!positions.empty()) positions.append(",");
    append_xyz(positions, p);
  }
  for (const Triangle& t : shown.triangles) {
    if (!indices.empty()) indices.append(",");
    indices.append(std::to_string(t[0]))
        .append(",")
        .append(std::to_string(t[1]))
        .append(",")
        .append(std::to_string(t[2]));
  }
  return "{\"name\":" + quoted(layer.name) + ",\"label\":" + quoted(layer.label) +
         ",\"colour\":" + quoted(layer.colour) + ",\"opacity\":" + num(layer.opacity) +
         ",\"source_triangles\":" + std::to_string(layer.mesh_mm.triangles.size()) +
         ",\"positions\":[" + positions + "],\"indices\":[" + indices + "]}";
}

bool copy_three(const std::filesystem::path& viewer, const ViewerOptions& o, std::string& note) {
  const std::filesystem::path three = o.three_dir / "three.min.js",
                              controls = o.three_dir / "examples/js/controls/OrbitControls.js";
  for (const auto& p : {three, controls, o.three_licence})
    if (!std::filesystem::exists(p)) {
      note = "the 3D view needs three.js: " + p.string() +
             " is missing (install the Debian package libjs-three and run plan again)";
      return false;
    }
  const auto overwrite = std::filesystem::copy_options::overwrite_existing;
  std::filesystem::copy_file(three, viewer / "three.min.js", overwrite);
  std::filesystem::copy_file(controls, viewer / "OrbitControls.js", overwrite);
  std::filesystem::copy_file(o.three_licence, viewer / "three-LICENSE.txt", overwrite);
  return true;
}

}  // namespace

ViewerResult write_viewer(const std::filesystem::path& dir, const std::vector<ViewerLayer>& layers,
                          const std::vector<std::vector<Eigen::Vector3d>>& cuts,
                          const std::vector<ViewerMarker>& markers, const ViewerOptions& options) {
  const std::filesystem::path viewer = dir / "viewer";
  std::filesystem::create_directories(viewer);
  ViewerResult result;
  result.available = copy_three(viewer, options, result.note);
  std::string js = "window.FLEXCAST_SCENE = {\"units\":\"mm\",\"layers\":[";
  for (std::size_t i = 0; i < layers.size(); ++i) {
    const IndexedMesh shown =
        decimate_for_viewer(layers[i].mesh_mm, options.max_triangles_per_layer);
    result.layer_triangles.push_back(shown.triangles.size());
    js.append(i ? ",\n" : "\n").append(layer_json(layers[i], shown));
  }
  js += "],\n\"cuts\":[";
  for (std::size_t c = 0; c < cuts.size(); ++c) {
    js += std::string(c ? "," : "") + "{\"number\":" + std::to_string(c + 1) + ",\"points\":[";
    for (std::size_t i = 0; i < cuts[c].size(); ++i)
      js.append(i ? "," : "").append(point(cuts[c][i]));
    js += "]}";
  }
  js += "],\n\"markers\":[";
  for (std::size_t m = 0; m < markers.size(); ++m)
    js += std::string(m ? "," : "") + "{\"label\":" + quoted(markers[m].label) +
          ",\"kind\":" + quoted(markers[m].kind) + ",\"point\":" + point(markers[m].point_mm) +
          ",\"top_z_mm\":" + num(markers[m].top_z_mm) +
          ",\"diameter_mm\":" + num(markers[m].diameter_mm) + "}";
  js += "]};\n";
  write_file_atomically(viewer / "scene.js", js);
  write_file_atomically(viewer / "viewer.js", kViewerJs);
  return result;
}

std::string viewer_html(const ViewerResult& viewer) {
  std::string html =
      "<div class=\"viewer-box\"><div id=\"viewer-controls\"></div><div id=\"viewer\">";
  if (!viewer.available) html += "<p class=\"warning\">" + xml_escape(viewer.note) + "</p>";
  html += "</div></div>\n";
  if (viewer.available)
    html +=
        "<script src=\"viewer/three.min.js\"></script>\n<script "
        "src=\"viewer/OrbitControls.js\"></script>\n"
        "<script src=\"viewer/scene.js\"></script>\n<script src=\"viewer/viewer.js\"></script>\n";
  return html;
}

}  // namespace flexcast
