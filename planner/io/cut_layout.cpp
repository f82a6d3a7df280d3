#include "planner/io/cut_layout.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>

#include "planner/errors.h"
#include "planner/io/atomic_file.h"
#include "planner/text_format.h"

namespace flexcast {

namespace {

/// Relative precision of positions that made a round trip through text: 9 significant digits
/// (5e-9, older patches.ply files) plus a scale factor carried with 10 digits (5e-10).
constexpr double kPositionRelativePrecision = 1e-8;
/// Tail bound of the sketch comparison, in standard deviations of the rounding noise: with random
/// signs, Hoeffding's inequality puts a false refusal below 2 exp(-8^2 / 2) = 3e-14.
constexpr double kSketchDeviations = 8.0;

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

/// A fixed pseudo-random unit direction for projection k.
Eigen::Vector3d sketch_direction(std::size_t k) {
  Eigen::Vector3d d;
  for (int c = 0; c < 3; ++c)
    d[c] =
        static_cast<double>(splitmix64(k * 3 + c + 0x5eed) >> 11) / 9007199254740992.0 * 2.0 - 1.0;
  return d.normalized();
}

std::string topology_hash(const std::vector<Triangle>& triangles) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (const Triangle& t : triangles)
    for (std::uint32_t v : t)
      for (int b = 0; b < 4; ++b) {
        h ^= (v >> (8 * b)) & 0xffu;
        h *= 0x100000001b3ull;
      }
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

/// A stretch for JSON: +inf (a piece that stays on the cast) is written as null.
nlohmann::json stretch_json(double stretch) {
  return std::isfinite(stretch) ? nlohmann::json(stretch) : nlohmann::json(nullptr);
}

double stretch_from_json(const nlohmann::json& j) {
  return j.is_null() ? std::numeric_limits<double>::infinity() : j.get<double>();
}

nlohmann::json stretches_json(const std::vector<double>& stretches) {
  nlohmann::json out = nlohmann::json::array();
  for (double s : stretches) out.push_back(stretch_json(s));
  return out;
}

std::vector<double> stretches_from_json(const nlohmann::json& doc, const char* key) {
  std::vector<double> out;
  if (doc.contains(key))
    for (const auto& s : doc.at(key)) out.push_back(stretch_from_json(s));
  return out;
}

nlohmann::json infeasible_json(const std::vector<InfeasiblePiece>& pieces) {
  nlohmann::json out = nlohmann::json::array();
  for (const InfeasiblePiece& p : pieces)
    out.push_back({{"piece", p.piece}, {"stretch", stretch_json(p.stretch)}, {"reason", p.reason}});
  return out;
}

// The gate's keys (issue 17). A layout written before them is feasible when its stretch is
// within its limit, and unverified.
void read_feasibility(const nlohmann::json& doc, CutLayout& layout) {
  layout.feasible = doc.value("feasible", layout.max_stretch <= layout.max_stretch_limit);
  if (doc.contains("infeasible_pieces"))
    for (const auto& p : doc.at("infeasible_pieces"))
      layout.infeasible_pieces.push_back({p.at("piece").get<std::size_t>(),
                                          stretch_from_json(p.at("stretch")),
                                          p.value("reason", "")});
  layout.piece_max_stretch = stretches_from_json(doc, "piece_max_stretch");
  layout.verified = doc.value("verified", false);
  if (doc.contains("verified_max_stretch"))
    layout.verified_max_stretch = stretch_from_json(doc.at("verified_max_stretch"));
  layout.verified_edge_mm = doc.value("verified_edge_mm", 0.0);
  layout.piece_verified_stretch = stretches_from_json(doc, "piece_verified_stretch");
  layout.restored_cuts = doc.value("restored_cuts", std::size_t{0});
  layout.tortuosity = doc.value("tortuosity", 0.0);
  layout.staircase_tortuosity = doc.value("staircase_tortuosity", 0.0);
}

/// A vertex index for JSON: kNoCutVertex (a point inside a face) is written as -1.
nlohmann::json cut_vertices_json(const std::vector<std::uint32_t>& vertices) {
  nlohmann::json out = nlohmann::json::array();
  for (std::uint32_t v : vertices)
    out.push_back(v == kNoCutVertex ? nlohmann::json(-1) : nlohmann::json(v));
  return out;
}

std::vector<std::uint32_t> cut_vertices_from_json(const nlohmann::json& j) {
  std::vector<std::uint32_t> out;
  for (const auto& v : j)
    out.push_back(v.get<std::int64_t>() < 0 ? kNoCutVertex : v.get<std::uint32_t>());
  return out;
}

}  // namespace

std::vector<std::string> layout_refusals(const CutLayout& layout) {
  std::vector<std::string> why;
  const std::string limit = format_number(layout.max_stretch_limit, 6);
  for (const InfeasiblePiece& p : layout.infeasible_pieces)
    why.push_back("piece " + std::to_string(p.piece) + " " + p.reason + " (limit " + limit + ")");
  if (!layout.feasible && why.empty()) why.push_back("the layout is marked infeasible");
  if (!(layout.max_stretch <= layout.max_stretch_limit))
    why.push_back("its recorded stretch " + format_number(layout.max_stretch, 6) +
                  " is over its limit " + limit);
  if (layout.verified && !(layout.verified_max_stretch <= layout.max_stretch_limit))
    why.push_back("its verified stretch " + format_number(layout.verified_max_stretch, 6) +
                  " is over its limit " + limit);
  return why;
}

double cut_tortuosity(const std::vector<Cut>& cuts, double step_mm, double min_length_mm) {
  double weighted = 0, weight = 0;
  for (const Cut& cut : cuts) {
    const std::vector<Eigen::Vector3d>& p = cut.points_mm;
    double length = 0;
    for (std::size_t i = 1; i < p.size(); ++i) length += (p[i] - p[i - 1]).norm();
    if (length <= min_length_mm) continue;
    // Walk the polyline, dropping a sample every step_mm of arc length, and the end.
    double resampled = 0, next = step_mm, along = 0;
    Eigen::Vector3d last = p.front();
    for (std::size_t i = 1; i < p.size(); ++i) {
      const double segment = (p[i] - p[i - 1]).norm();
      while (segment > 0 && next <= along + segment) {
        const Eigen::Vector3d at = p[i - 1] + (next - along) / segment * (p[i] - p[i - 1]);
        resampled += (at - last).norm();
        last = at;
        next += step_mm;
      }
      along += segment;
    }
    resampled += (p.back() - last).norm();
    if (resampled <= 0) continue;
    weighted += length * (length / resampled);
    weight += length;
  }
  return weight > 0 ? weighted / weight : 0.0;
}

MeshFingerprint mesh_fingerprint(const IndexedMesh& mesh_mm) {
  MeshFingerprint f;
  f.vertices = mesh_mm.positions.size();
  f.faces = mesh_mm.triangles.size();
  f.topology_hash = topology_hash(mesh_mm.triangles);
  if (mesh_mm.positions.empty()) return f;
  f.bbox_min_mm = f.bbox_max_mm = mesh_mm.positions.front();
  std::array<Eigen::Vector3d, kPositionSketchSize> directions;
  for (std::size_t k = 0; k < kPositionSketchSize; ++k) directions[k] = sketch_direction(k);
  for (std::size_t i = 0; i < mesh_mm.positions.size(); ++i) {
    const Eigen::Vector3d& p = mesh_mm.positions[i];
    f.bbox_min_mm = f.bbox_min_mm.cwiseMin(p);
    f.bbox_max_mm = f.bbox_max_mm.cwiseMax(p);
    const std::uint64_t signs = splitmix64(i);
    for (std::size_t k = 0; k < kPositionSketchSize; ++k)
      f.position_sketch_mm[k] += ((signs >> k) & 1u ? 1.0 : -1.0) * p.dot(directions[k]);
  }
  return f;
}

bool same_mesh(const MeshFingerprint& a, const MeshFingerprint& b) {
  if (a.vertices != b.vertices || a.faces != b.faces || a.topology_hash != b.topology_hash)
    return false;
  // The largest coordinate bounds every position's rounding error.
  const double reach_mm =
      std::max({a.bbox_min_mm.cwiseAbs().maxCoeff(), a.bbox_max_mm.cwiseAbs().maxCoeff(),
                b.bbox_min_mm.cwiseAbs().maxCoeff(), b.bbox_max_mm.cwiseAbs().maxCoeff()});
  const double position_tolerance_mm = kPositionRelativePrecision * reach_mm;
  if ((a.bbox_min_mm - b.bbox_min_mm).cwiseAbs().maxCoeff() > position_tolerance_mm ||
      (a.bbox_max_mm - b.bbox_max_mm).cwiseAbs().maxCoeff() > position_tolerance_mm)
    return false;
  const double sketch_tolerance_mm =
      kSketchDeviations * position_tolerance_mm * std::sqrt(static_cast<double>(a.vertices));
  for (std::size_t k = 0; k < kPositionSketchSize; ++k)
    if (std::abs(a.position_sketch_mm[k] - b.position_sketch_mm[k]) > sketch_tolerance_mm)
      return false;
  return true;
}

std::string describe(const MeshFingerprint& f) {
  const Eigen::Vector3d size = f.bbox_max_mm - f.bbox_min_mm;
  return std::to_string(f.vertices) + " vertices, " + std::to_string(f.faces) + " faces, " +
         format_number(size.x()) + " x " + format_number(size.y()) + " x " +
         format_number(size.z()) + " mm";
}

void write_cut_layout(const CutLayout& layout, const std::filesystem::path& path) {
  nlohmann::json cuts = nlohmann::json::array();
  for (const Cut& c : layout.cuts) {
    nlohmann::json points = nlohmann::json::array();
    for (const Eigen::Vector3d& p : c.points_mm) points.push_back({p.x(), p.y(), p.z()});
    cuts.push_back({{"id", c.id},
                    {"patches", {c.patches[0], c.patches[1]}},
                    {"vertices", cut_vertices_json(c.vertices)},
                    {"points_mm", points},
                    {"length_mm", c.length_mm}});
    if (!c.staircase_vertices.empty()) cuts.back()["staircase_vertices"] = c.staircase_vertices;
    if (!c.faces.empty()) cuts.back()["faces"] = c.faces;
  }
  const nlohmann::json doc = {
      {"format", "flexcast.cut_layout/1"},
      {"mesh",
       {{"file", layout.mesh_file},
        {"scale_to_mm", layout.scale_to_mm},
        {"vertices", layout.mesh.vertices},
        {"faces", layout.mesh.faces},
        {"topology_hash", layout.mesh.topology_hash},
        {"bbox_min_mm",
         {layout.mesh.bbox_min_mm.x(), layout.mesh.bbox_min_mm.y(), layout.mesh.bbox_min_mm.z()}},
        {"bbox_max_mm",
         {layout.mesh.bbox_max_mm.x(), layout.mesh.bbox_max_mm.y(), layout.mesh.bbox_max_mm.z()}},
        {"position_sketch_mm", layout.mesh.position_sketch_mm}}},
      {"cuts", cuts},
      {"total_cut_length_mm", layout.total_cut_length_mm},
      {"pieces", layout.pieces},
      {"piece_of_face", layout.piece_of_face},
      {"initial_patches", layout.initial_patches},
      {"max_stretch", stretch_json(layout.max_stretch)},
      {"max_stretch_limit", layout.max_stretch_limit},
      {"orientation_up",
       {layout.orientation_up.x(), layout.orientation_up.y(), layout.orientation_up.z()}},
      {"face_max_stretch", stretches_json(layout.face_max_stretch)},
      {"piece_pull", layout.piece_pull},
      {"extraction_start", layout.extraction_start},
      {"feasible", layout.feasible},
      {"infeasible_pieces", infeasible_json(layout.infeasible_pieces)},
      {"piece_max_stretch", stretches_json(layout.piece_max_stretch)},
      {"verified", layout.verified},
      {"verified_max_stretch", stretch_json(layout.verified_max_stretch)},
      {"verified_edge_mm", layout.verified_edge_mm},
      {"piece_verified_stretch", stretches_json(layout.piece_verified_stretch)},
      {"restored_cuts", layout.restored_cuts},
      {"tortuosity", layout.tortuosity},
      {"staircase_tortuosity", layout.staircase_tortuosity},
  };
  write_file_atomically(path, doc.dump(1) + '\n');
}

CutLayout read_cut_layout(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw IoError(path.string() + ": cannot open: " + std::strerror(errno));
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw InvalidMesh(path.string() + ": not valid JSON at byte " + std::to_string(e.byte) + ": " +
                      e.what());
  }
  const std::string src = path.string();
  try {
    if (doc.value("format", "") != "flexcast.cut_layout/1")
      throw InvalidMesh(src + ": 'format' is not flexcast.cut_layout/1; is this a cut layout?");
    CutLayout layout;
    const auto& mesh = doc.at("mesh");
    layout.mesh_file = mesh.at("file").get<std::string>();
    layout.scale_to_mm = mesh.at("scale_to_mm").get<double>();
    layout.mesh.vertices = mesh.at("vertices").get<std::size_t>();
    layout.mesh.faces = mesh.at("faces").get<std::size_t>();
    if (!mesh.contains("position_sketch_mm"))
      throw InvalidMesh(
          src +
          ": the layout was written by an older flexmold (no mesh.position_sketch_mm); "
          "run flexmold unfold again (or flexmold plan --force)");
    layout.mesh.topology_hash = mesh.at("topology_hash").get<std::string>();
    const auto low = mesh.at("bbox_min_mm").get<std::array<double, 3>>();
    const auto high = mesh.at("bbox_max_mm").get<std::array<double, 3>>();
    layout.mesh.bbox_min_mm = Eigen::Vector3d(low[0], low[1], low[2]);
    layout.mesh.bbox_max_mm = Eigen::Vector3d(high[0], high[1], high[2]);
    layout.mesh.position_sketch_mm =
        mesh.at("position_sketch_mm").get<std::array<double, kPositionSketchSize>>();
    for (const auto& c : doc.at("cuts")) {
      Cut cut;
      cut.id = c.at("id").get<std::uint32_t>();
      cut.patches = c.at("patches").get<std::array<std::int32_t, 2>>();
      cut.vertices = cut_vertices_from_json(c.at("vertices"));
      cut.staircase_vertices = c.value("staircase_vertices", std::vector<std::uint32_t>{});
      cut.faces = c.value("faces", std::vector<std::uint32_t>{});
      for (const auto& p : c.at("points_mm")) {
        const auto xyz = p.get<std::array<double, 3>>();
        cut.points_mm.emplace_back(xyz[0], xyz[1], xyz[2]);
      }
      cut.length_mm = c.at("length_mm").get<double>();
      if (cut.vertices.size() != cut.points_mm.size() || cut.points_mm.size() < 2)
        throw InvalidMesh(src + ": cut " + std::to_string(cut.id) +
                          " needs at least 2 points and one vertex index (or -1) per point");
      layout.cuts.push_back(std::move(cut));
    }
    layout.total_cut_length_mm = doc.at("total_cut_length_mm").get<double>();
    layout.pieces = doc.at("pieces").get<std::size_t>();
    layout.piece_of_face = doc.at("piece_of_face").get<std::vector<std::int32_t>>();
    layout.initial_patches = doc.at("initial_patches").get<std::size_t>();
    layout.max_stretch = stretch_from_json(doc.at("max_stretch"));
    layout.max_stretch_limit = doc.at("max_stretch_limit").get<double>();
    const auto up = doc.at("orientation_up").get<std::array<double, 3>>();
    layout.orientation_up = Eigen::Vector3d(up[0], up[1], up[2]);
    layout.face_max_stretch = stretches_from_json(doc, "face_max_stretch");
    layout.piece_pull = doc.value("piece_pull", std::vector<std::string>{});
    if (!layout.piece_pull.empty() && layout.piece_pull.size() != layout.pieces)
      throw InvalidMesh(src + ": piece_pull has " + std::to_string(layout.piece_pull.size()) +
                        " entries for " + std::to_string(layout.pieces) + " pieces");
    for (const std::string& pull : layout.piece_pull)
      if (pull != "standard" && pull != "gentle")
        throw InvalidMesh(src + ": piece_pull holds '" + pull +
                          "'; expected \"standard\" or \"gentle\"");
    layout.extraction_start = doc.value("extraction_start", std::vector<std::string>{});
    read_feasibility(doc, layout);
    if (!layout.piece_of_face.empty() && layout.piece_of_face.size() != layout.mesh.faces)
      throw InvalidMesh(src + ": piece_of_face has " + std::to_string(layout.piece_of_face.size()) +
                        " entries for a mesh of " + std::to_string(layout.mesh.faces) + " faces");
    return layout;
  } catch (const nlohmann::json::exception& e) {
    throw InvalidMesh(src + ": malformed cut layout: " + e.what());
  }
}

}  // namespace flexcast
