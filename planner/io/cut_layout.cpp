#include "io/cut_layout.h"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>

#include "errors.h"

namespace flexcast {

MeshFingerprint mesh_fingerprint(const IndexedMesh& mesh_mm) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  auto mix = [&h](std::int64_t v) {
    for (int b = 0; b < 8; ++b) {
      h ^= static_cast<std::uint64_t>(v >> (8 * b)) & 0xff;
      h *= 0x100000001b3ull;
    }
  };
  for (const Eigen::Vector3d& p : mesh_mm.positions)
    for (int k = 0; k < 3; ++k) mix(std::llround(p[k] * 1000.0));
  for (const Triangle& t : mesh_mm.triangles)
    for (std::uint32_t v : t) mix(v);
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return {mesh_mm.positions.size(), mesh_mm.triangles.size(), hex};
}

void write_cut_layout(const CutLayout& layout, const std::filesystem::path& path) {
  nlohmann::json cuts = nlohmann::json::array();
  for (const Cut& c : layout.cuts) {
    nlohmann::json points = nlohmann::json::array();
    for (const Eigen::Vector3d& p : c.points_mm) points.push_back({p.x(), p.y(), p.z()});
    cuts.push_back({{"id", c.id},
                    {"patches", {c.patches[0], c.patches[1]}},
                    {"vertices", c.vertices},
                    {"points_mm", points},
                    {"length_mm", c.length_mm}});
  }
  const nlohmann::json doc = {
      {"format", "flexcast.cut_layout/1"},
      {"mesh",
       {{"file", layout.mesh_file},
        {"scale_to_mm", layout.scale_to_mm},
        {"vertices", layout.mesh.vertices},
        {"faces", layout.mesh.faces},
        {"position_hash", layout.mesh.position_hash}}},
      {"cuts", cuts},
      {"total_cut_length_mm", layout.total_cut_length_mm},
      {"pieces", layout.pieces},
      {"piece_of_face", layout.piece_of_face},
      {"initial_patches", layout.initial_patches},
      {"max_stretch", layout.max_stretch},
      {"max_stretch_limit", layout.max_stretch_limit},
      {"orientation_up", {layout.orientation_up.x(), layout.orientation_up.y(), layout.orientation_up.z()}},
      {"face_max_stretch", layout.face_max_stretch},
      {"piece_pull", layout.piece_pull},
  };
  std::filesystem::path temporary = path;
  temporary += ".partial";
  {
    std::ofstream out(temporary, std::ios::trunc);
    if (!out) throw IoError(path.string() + ": cannot create: " + std::strerror(errno));
    out << doc.dump(1) << '\n';
    if (!out) throw IoError(path.string() + ": write failed: " + std::strerror(errno));
  }
  std::error_code ec;
  std::filesystem::rename(temporary, path, ec);
  if (ec) throw IoError(path.string() + ": cannot rename into place: " + ec.message());
}

CutLayout read_cut_layout(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw IoError(path.string() + ": cannot open: " + std::strerror(errno));
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw InvalidMesh(path.string() + ": not valid JSON at byte " + std::to_string(e.byte) + ": " + e.what());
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
    layout.mesh.position_hash = mesh.at("position_hash").get<std::string>();
    for (const auto& c : doc.at("cuts")) {
      Cut cut;
      cut.id = c.at("id").get<std::uint32_t>();
      cut.patches = c.at("patches").get<std::array<std::int32_t, 2>>();
      cut.vertices = c.at("vertices").get<std::vector<std::uint32_t>>();
      for (const auto& p : c.at("points_mm")) {
        const auto xyz = p.get<std::array<double, 3>>();
        cut.points_mm.emplace_back(xyz[0], xyz[1], xyz[2]);
      }
      cut.length_mm = c.at("length_mm").get<double>();
      if (cut.vertices.size() != cut.points_mm.size() || cut.points_mm.size() < 2)
        throw InvalidMesh(src + ": cut " + std::to_string(cut.id) +
                          " needs at least 2 points and one vertex index per point");
      layout.cuts.push_back(std::move(cut));
    }
    layout.total_cut_length_mm = doc.at("total_cut_length_mm").get<double>();
    layout.pieces = doc.at("pieces").get<std::size_t>();
    layout.piece_of_face = doc.at("piece_of_face").get<std::vector<std::int32_t>>();
    layout.initial_patches = doc.at("initial_patches").get<std::size_t>();
    layout.max_stretch = doc.at("max_stretch").get<double>();
    layout.max_stretch_limit = doc.at("max_stretch_limit").get<double>();
    const auto up = doc.at("orientation_up").get<std::array<double, 3>>();
    layout.orientation_up = Eigen::Vector3d(up[0], up[1], up[2]);
    layout.face_max_stretch = doc.value("face_max_stretch", std::vector<double>{});
    layout.piece_pull = doc.value("piece_pull", std::vector<std::string>{});
    if (!layout.piece_pull.empty() && layout.piece_pull.size() != layout.pieces)
      throw InvalidMesh(src + ": piece_pull has " + std::to_string(layout.piece_pull.size()) + " entries for " +
                        std::to_string(layout.pieces) + " pieces");
    for (const std::string& pull : layout.piece_pull)
      if (pull != "standard" && pull != "gentle")
        throw InvalidMesh(src + ": piece_pull holds '" + pull + "'; expected \"standard\" or \"gentle\"");
    if (!layout.piece_of_face.empty() && layout.piece_of_face.size() != layout.mesh.faces)
      throw InvalidMesh(src + ": piece_of_face has " + std::to_string(layout.piece_of_face.size()) +
                        " entries for a mesh of " + std::to_string(layout.mesh.faces) + " faces");
    return layout;
  } catch (const nlohmann::json::exception& e) {
    throw InvalidMesh(src + ": malformed cut layout: " + e.what());
  }
}

}  // namespace flexcast
