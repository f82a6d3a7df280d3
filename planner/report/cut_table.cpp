#include "planner/report/cut_table.h"

#include <algorithm>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>

namespace flexcast {
namespace {

using EdgeKey = std::pair<std::uint32_t, std::uint32_t>;

EdgeKey key(std::uint32_t a, std::uint32_t b) {
  return a < b ? EdgeKey{a, b} : EdgeKey{b, a};
}

std::map<EdgeKey, std::vector<std::uint32_t>> faces_of_edges(const IndexedMesh& mesh) {
  std::map<EdgeKey, std::vector<std::uint32_t>> out;
  for (std::uint32_t f = 0; f < mesh.triangles.size(); ++f)
    for (int k = 0; k < 3; ++k)
      out[key(mesh.triangles[f][k], mesh.triangles[f][(k + 1) % 3])].push_back(f);
  return out;
}

std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

}  // namespace

std::vector<CutRow> cut_rows(const IndexedMesh& mesh_mm, const nlohmann::json& layout,
                             const nlohmann::json& mold) {
  const auto edges = faces_of_edges(mesh_mm);
  const std::vector<std::int32_t> piece_of_face =
      layout.value("piece_of_face", std::vector<std::int32_t>(mesh_mm.triangles.size(), 0));
  std::map<std::uint32_t, int> pegs_of_cut;
  for (const nlohmann::json& c : mold.value("cuts", nlohmann::json::array()))
    if (c.contains("pegs") && c.contains("id"))
      pegs_of_cut[c.at("id").get<std::uint32_t>()] = c.at("pegs").get<int>();
  std::vector<CutRow> rows;
  for (const nlohmann::json& c : layout.value("cuts", nlohmann::json::array())) {
    CutRow row;
    const auto id = c.value("id", static_cast<std::uint32_t>(rows.size()));
    row.number = id + 1;
    row.length_mm = c.value("length_mm", 0.0);
    if (const auto it = pegs_of_cut.find(id); it != pegs_of_cut.end()) row.pegs = it->second;
    if (c.contains("patches")) row.patches = c.at("patches").get<std::array<std::int32_t, 2>>();
    const std::vector<std::uint32_t> vertices = c.value("vertices", std::vector<std::uint32_t>{});
    for (std::size_t i = 0; i + 1 < vertices.size(); ++i) {
      const auto it = edges.find(key(vertices[i], vertices[i + 1]));
      if (it == edges.end()) continue;
      for (std::uint32_t f : it->second)
        if (f < piece_of_face.size()) row.pieces.push_back(piece_of_face[f]);
    }
    std::sort(row.pieces.begin(), row.pieces.end());
    row.pieces.erase(std::unique(row.pieces.begin(), row.pieces.end()), row.pieces.end());
    rows.push_back(row);
  }
  return rows;
}

std::string cut_table_html(const std::vector<CutRow>& rows, std::size_t total_pegs) {
  std::string html =
      "<table class=\"cuts\">\n<tr><th>Cut</th><th>Length "
      "(mm)</th><th>Pegs</th><th>Separates</th></tr>\n";
  double total_mm = 0;
  bool per_cut_pegs = true;
  for (const CutRow& r : rows) {
    total_mm += r.length_mm;
    per_cut_pegs = per_cut_pegs && r.pegs >= 0;
    std::string sides;
    if (r.pieces.size() == 1) sides = "slit in piece " + std::to_string(r.pieces[0] + 1);
    for (std::size_t i = 0; r.pieces.size() > 1 && i < r.pieces.size(); ++i)
      sides += (i ? (i + 1 == r.pieces.size() ? " and " : ", ") : "pieces ") +
               std::to_string(r.pieces[i] + 1);
    if (r.patches[0] >= 0)
      sides +=
          " (patches " + std::to_string(r.patches[0]) + " | " + std::to_string(r.patches[1]) + ")";
    html += "<tr><td>" + std::to_string(r.number) + "</td><td>" + fixed(r.length_mm, 1) +
            "</td><td>" + (r.pegs >= 0 ? std::to_string(r.pegs) : "–") + "</td><td>" + sides +
            "</td></tr>\n";
  }
  html += "<tr class=\"total\"><td>all " + std::to_string(rows.size()) + "</td><td>" +
          fixed(total_mm, 1) + "</td><td>" + std::to_string(total_pegs) +
          (per_cut_pegs ? "" : " on the mold") + "</td><td></td></tr>\n";
  return html + "</table>\n";
}

}  // namespace flexcast
