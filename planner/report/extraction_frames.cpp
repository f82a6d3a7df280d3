#include "planner/report/extraction_frames.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>

#include "planner/errors.h"
#include "planner/extraction/extraction_cast.h"
#include "planner/extraction/extraction_simulation.h"
#include "planner/extraction/mold_piece.h"
#include "planner/render/ray_cast_renderer.h"
#include "planner/report/svg_plot.h"
#include "planner/unfolder/unfolder.h"

namespace flexcast {
namespace {

// The piece with the highest recorded stretch (verified when there is a verification).
int worst_piece(const nlohmann::json& layout) {
  std::vector<double> stretch = layout.value("piece_verified_stretch", std::vector<double>{});
  if (stretch.empty()) stretch = layout.value("piece_max_stretch", std::vector<double>{});
  if (stretch.empty()) return 0;
  const auto worst = std::max_element(stretch.begin(), stretch.end(), [](double a, double b) {
    return (std::isfinite(a) ? a : 1e300) < (std::isfinite(b) ? b : 1e300);
  });
  return static_cast<int>(worst - stretch.begin());
}

// Edges of cuts that run inside `piece` (both sides in it): the slits the simulation opens.
std::vector<MeshEdge> slit_edges(const IndexedMesh& mesh, const nlohmann::json& layout,
                                 const std::vector<std::int32_t>& piece_of_face, int piece) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> in_piece;
  for (std::uint32_t f = 0; f < mesh.triangles.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      std::uint32_t a = mesh.triangles[f][k], b = mesh.triangles[f][(k + 1) % 3];
      if (a > b) std::swap(a, b);
      in_piece[{a, b}] += piece_of_face[f] == piece ? 1 : 0;
    }
  std::vector<MeshEdge> out;
  for (const nlohmann::json& c : layout.value("cuts", nlohmann::json::array())) {
    const std::vector<std::uint32_t> v = c.value("vertices", std::vector<std::uint32_t>{});
    for (std::size_t i = 0; i + 1 < v.size(); ++i) {
      const auto it = in_piece.find({std::min(v[i], v[i + 1]), std::max(v[i], v[i + 1])});
      if (it != in_piece.end() && it->second == 2) out.push_back({v[i], v[i + 1]});
    }
  }
  return out;
}

// The cast in grey and the piece at frame `index`, each simulation triangle coloured by the
// recorded stretch of the face it came from.
void render_frame(const IndexedMesh& cast, const ExtractionResult& r, std::size_t index,
                  const std::vector<std::uint32_t>& piece_source_face,
                  const std::vector<double>& face_stretch, double limit, const RenderOptions& ro,
                  const std::filesystem::path& png, double& worst) {
  IndexedMesh scene = cast;
  std::vector<Rgb> colours(scene.triangles.size(), Rgb{175, 175, 175});
  const auto offset = static_cast<std::uint32_t>(scene.positions.size());
  scene.positions.insert(scene.positions.end(), r.frames[index].begin(), r.frames[index].end());
  worst = 1;
  for (std::size_t t = 0; t < r.simulation_mesh.triangles.size(); ++t) {
    const Triangle& tri = r.simulation_mesh.triangles[t];
    scene.triangles.push_back({tri[0] + offset, tri[1] + offset, tri[2] + offset});
    const std::uint32_t piece_face =
        t < r.simulation_source_face.size() ? r.simulation_source_face[t] : 0;
    const std::uint32_t face =
        piece_face < piece_source_face.size() ? piece_source_face[piece_face] : 0;
    const double stretch = face < face_stretch.size() ? face_stretch[face] : 1.0;
    colours.push_back(stretch_colour(stretch, limit));
    worst = std::max(worst, stretch);
  }
  write_png(render_face_colours(scene, colours, ro), png);
}

}  // namespace

ExtractionFrames write_extraction_frames(const std::filesystem::path& dir,
                                         const IndexedMesh& mesh_mm, const nlohmann::json& layout,
                                         const ExtractionFrameOptions& options) {
  ExtractionFrames out;
  const std::vector<std::int32_t> piece_of_face =
      layout.value("piece_of_face", std::vector<std::int32_t>{});
  if (piece_of_face.size() != mesh_mm.triangles.size() || options.frames < 2) return out;
  out.piece = worst_piece(layout);
  std::vector<std::uint32_t> faces;
  for (std::uint32_t f = 0; f < piece_of_face.size(); ++f)
    if (piece_of_face[f] == out.piece) faces.push_back(f);
  if (faces.empty()) {
    out.piece = -1;
    return out;
  }
  const MoldPiece piece =
      make_mold_piece(mesh_mm, faces, slit_edges(mesh_mm, layout, piece_of_face, out.piece));
  ExtractionOptions eo;
  eo.target_edge_mm = options.target_edge_mm;
  eo.max_steps = options.max_steps;
  eo.iterations_per_step = options.iterations_per_step;
  const std::vector<std::string> pulls = layout.value("piece_pull", std::vector<std::string>{});
  if (out.piece < static_cast<int>(pulls.size()) && pulls[out.piece] == "gentle")
    eo = gentle_pull(eo);
  eo.record_frames_every = std::max(1, eo.max_steps / 200);
  const ExtractionCast cast(mesh_mm);
  const ExtractionResult r = simulate_extraction(cast, piece.mesh, eo);
  out.status = extraction_status_name(r.status);
  out.max_stretch = r.max_principal_stretch;
  if (r.frames.empty()) return out;
  const double limit = layout.value("max_stretch_limit", 1.5);
  const std::vector<double> face_stretch = layout.value("face_max_stretch", std::vector<double>{});
  RenderOptions ro;
  ro.view_width_px = ro.view_height_px = options.view_px;
  ro.view_directions = {{-1, -0.6, -0.5}};
  ro.use_frame_box = true;
  ro.frame_box = bounding_box(mesh_mm);
  const std::size_t count = std::min<std::size_t>(options.frames, r.frames.size());
  for (std::size_t k = 0; k < count; ++k) {
    const std::size_t index = count > 1 ? k * (r.frames.size() - 1) / (count - 1) : 0;
    for (const Eigen::Vector3d& p : r.frames[index])
      ro.frame_box.min = ro.frame_box.min.cwiseMin(p),
      ro.frame_box.max = ro.frame_box.max.cwiseMax(p);
  }
  for (std::size_t k = 0; k < count; ++k) {
    const std::size_t index = count > 1 ? k * (r.frames.size() - 1) / (count - 1) : 0;
    char name[48];
    std::snprintf(name, sizeof name, "extraction_%02zu.png", k + 1);
    double worst = 1;
    render_frame(mesh_mm, r, index, piece.source_face, face_stretch, limit, ro, dir / name, worst);
    out.png_files.push_back(name);
    out.steps.push_back(r.frame_steps[index]);
    out.frame_max_stretch.push_back(worst);
  }
  return out;
}

std::string svg_extraction_frames(const ExtractionFrames& frames, int view_px, double limit) {
  const int columns = 4, caption = 20, bar_space = 150;
  const int rows = (static_cast<int>(frames.png_files.size()) + columns - 1) / columns;
  const int width = columns * view_px + bar_space,
            height = std::max(rows * (view_px + caption), 280);
  std::string s =
      "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"heat-map extraction\" width=\"" +
      std::to_string(width) + "\" height=\"" + std::to_string(height) + "\" viewBox=\"0 0 " +
      std::to_string(width) + " " + std::to_string(height) +
      "\" font-family=\"sans-serif\" font-size=\"12\">\n";
  for (std::size_t k = 0; k < frames.png_files.size(); ++k) {
    const int x = static_cast<int>(k % columns) * view_px,
              y = static_cast<int>(k / columns) * (view_px + caption);
    char label[96];
    std::snprintf(label, sizeof label, "%zu. step %d of the pull", k + 1, frames.steps[k]);
    s += "<text x=\"" + std::to_string(x + 4) + "\" y=\"" + std::to_string(y + 14) + "\">" +
         xml_escape(label) + "</text>\n<image href=\"" + xml_escape(frames.png_files[k]) +
         "\" x=\"" + std::to_string(x) + "\" y=\"" + std::to_string(y + caption) + "\" width=\"" +
         std::to_string(view_px) + "\" height=\"" + std::to_string(view_px) + "\"/>\n";
  }
  StretchColourBar bar;
  bar.limit = limit;
  bar.x_px = columns * view_px + 40;
  bar.y_px = 20;
  bar.height_px = height - 40;
  return s + svg_stretch_colour_bar(bar) + "</svg>\n";
}

}  // namespace flexcast
