#include "planner/moldgen/mold_summary.h"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>

#include "planner/errors.h"
#include "planner/io/atomic_file.h"

namespace flexcast {
namespace {

nlohmann::json vec(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}

Eigen::Vector3d to_vec(const nlohmann::json& j) {
  return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()};
}

}  // namespace

MoldSummary summarize_mold(const MoldResult& r, const MoldOptions& o,
                           const std::string& mold_file) {
  MoldSummary s;
  s.mold_file = mold_file;
  s.shell_thickness_mm = o.shell_thickness_mm;
  s.voxel_mm = r.voxel_mm;
  s.shaking_angle_deg = o.vents.shaking_angle_deg;
  s.cavity_volume_ml = r.cavity_volume_ml;
  s.mesh_volume_ml = r.mesh_volume_ml;
  s.pour_channel_volume_ml = r.pour_channel_volume_ml;
  s.vent_volume_ml = r.vent_volume_ml;
  s.cast_volume_ml = r.cast_volume_ml;
  s.orientation_up = r.up_mesh_frame;
  s.rotation = r.rotation;
  s.openings = r.openings;
  s.maxima = r.maxima;
  s.pegs = r.pegs;
  s.pieces = r.pieces;
  s.cuts = r.cut_openings;
  return s;
}

std::filesystem::path mold_summary_path(const std::filesystem::path& mold_file) {
  std::filesystem::path p = mold_file;
  return p.replace_extension(".json");
}

void write_mold_summary(const MoldSummary& s, const std::filesystem::path& path) {
  nlohmann::json openings = nlohmann::json::array();
  for (const MoldOpening& o : s.openings)
    openings.push_back({{"kind", o.pour ? "pour" : "vent"},
                        {"cavity_point_mm", vec(o.cavity_point_mm)},
                        {"hole_diameter_mm", o.hole_diameter_mm},
                        {"socket_diameter_mm", o.socket_diameter_mm},
                        {"socket_outer_diameter_mm", o.socket_outer_diameter_mm},
                        {"socket_top_z_mm", o.socket_top_z_mm},
                        {"covered_vertices", o.covered_vertices}});
  nlohmann::json pieces = nlohmann::json::array();
  for (const PrintedPiece& p : s.pieces)
    pieces.push_back({{"piece", p.piece},
                      {"volume_ml", p.volume_ml},
                      {"expected_volume_ml", p.expected_volume_ml},
                      {"cavity_area_cm2", p.area_cm2}});
  nlohmann::json cuts = nlohmann::json::array();
  for (const CutOpening& c : s.cuts)
    cuts.push_back({{"id", c.cut},
                    {"length_mm", c.length_mm},
                    {"open_length_mm", c.open_length_mm},
                    {"pegs", c.pegs}});
  nlohmann::json rotation = nlohmann::json::array();
  for (int i = 0; i < 3; ++i)
    rotation.push_back({s.rotation(i, 0), s.rotation(i, 1), s.rotation(i, 2)});
  const nlohmann::json doc = {{"format", "flexcast.mold/1"},
                              {"mold_file", s.mold_file},
                              {"shell_thickness_mm", s.shell_thickness_mm},
                              {"voxel_mm", s.voxel_mm},
                              {"shaking_angle_deg", s.shaking_angle_deg},
                              {"cavity_volume_ml", s.cavity_volume_ml},
                              {"mesh_volume_ml", s.mesh_volume_ml},
                              {"pour_channel_volume_ml", s.pour_channel_volume_ml},
                              {"vent_volume_ml", s.vent_volume_ml},
                              {"cast_volume_ml", s.cast_volume_ml},
                              {"orientation_up", vec(s.orientation_up)},
                              {"rotation_to_mold_frame", rotation},
                              {"openings", openings},
                              {"maxima", s.maxima},
                              {"pegs", s.pegs},
                              {"pieces", pieces},
                              {"cuts", cuts}};
  write_file_atomically(path, doc.dump(2) + '\n');
}

MoldSummary read_mold_summary(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in)
    throw IoError("cannot open " + path.string() + ": " + std::strerror(errno) +
                  " (MoldGen writes it next to the mold STL)");
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw InvalidMesh(path.string() + ": not JSON: " + e.what());
  }
  MoldSummary s;
  std::string key;
  try {
    auto get = [&](const char* k) -> const nlohmann::json& {
      key = k;
      return doc.at(k);
    };
    s.mold_file = get("mold_file").get<std::string>();
    s.shell_thickness_mm = get("shell_thickness_mm").get<double>();
    s.voxel_mm = get("voxel_mm").get<double>();
    s.shaking_angle_deg = get("shaking_angle_deg").get<double>();
    s.cavity_volume_ml = get("cavity_volume_ml").get<double>();
    s.mesh_volume_ml = get("mesh_volume_ml").get<double>();
    s.pour_channel_volume_ml = get("pour_channel_volume_ml").get<double>();
    s.vent_volume_ml = get("vent_volume_ml").get<double>();
    s.cast_volume_ml = get("cast_volume_ml").get<double>();
    s.orientation_up = to_vec(get("orientation_up"));
    const nlohmann::json& rot = get("rotation_to_mold_frame");
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) s.rotation(i, j) = rot.at(i).at(j).get<double>();
    for (const nlohmann::json& o : get("openings")) {
      MoldOpening m;
      m.pour = o.at("kind").get<std::string>() == "pour";
      m.cavity_point_mm = to_vec(o.at("cavity_point_mm"));
      m.hole_diameter_mm = o.at("hole_diameter_mm").get<double>();
      m.socket_diameter_mm = o.at("socket_diameter_mm").get<double>();
      m.socket_outer_diameter_mm = o.at("socket_outer_diameter_mm").get<double>();
      m.socket_top_z_mm = o.at("socket_top_z_mm").get<double>();
      m.covered_vertices = o.at("covered_vertices").get<std::size_t>();
      s.openings.push_back(m);
    }
    s.maxima = get("maxima").get<std::size_t>();
    s.pegs = get("pegs").get<std::size_t>();
    for (const nlohmann::json& p : doc.value("pieces", nlohmann::json::array()))
      s.pieces.push_back({p.at("piece").get<std::int32_t>(), p.at("volume_ml").get<double>(),
                          p.at("expected_volume_ml").get<double>(),
                          p.at("cavity_area_cm2").get<double>()});
    for (const nlohmann::json& c : doc.value("cuts", nlohmann::json::array())) {
      CutOpening o;
      o.cut = c.at("id").get<std::uint32_t>();
      o.length_mm = c.at("length_mm").get<double>();
      o.open_length_mm = c.at("open_length_mm").get<double>();
      o.pegs = c.value("pegs", std::size_t{0});
      s.cuts.push_back(o);
    }
  } catch (const nlohmann::json::exception& e) {
    throw InvalidMesh(path.string() + ": key '" + key + "' missing or malformed: " + e.what());
  }
  if (s.openings.empty() || !s.openings.front().pour)
    throw InvalidMesh(path.string() + ": key 'openings' must start with the pour hole");
  return s;
}

}  // namespace flexcast
