#include "planner/unfolder/simulation_proxy.h"

#include <algorithm>
#include <array>
#include <functional>
#include <limits>
#include <map>
#include <numeric>
#include <set>
#include <tuple>
#include <unordered_map>

#include "planner/mesh/disjoint_sets.h"
#include "planner/mesh/labelled_decimation.h"

namespace flexcast {
namespace {

// Euler characteristic and connectivity of every patch: a disk has V − E + F = 1 and one piece.
std::string first_non_disk_patch(const IndexedMesh& mesh, const std::vector<std::int32_t>& labels) {
  std::map<std::int32_t, std::set<std::uint32_t>> vertices;
  std::map<std::int32_t, std::set<std::pair<std::uint32_t, std::uint32_t>>> edges;
  std::map<std::int32_t, long> faces;
  DisjointSets sets(mesh.triangles.size());
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> face_of_edge;
  for (std::uint32_t f = 0; f < mesh.triangles.size(); ++f) {
    const std::int32_t l = labels[f];
    ++faces[l];
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = mesh.triangles[f][k], b = mesh.triangles[f][(k + 1) % 3];
      const auto e = std::minmax(a, b);
      vertices[l].insert(a);
      edges[l].insert(e);
      const auto [it, fresh] = face_of_edge.emplace(e, f);
      if (!fresh && labels[it->second] == l) sets.unite(f, it->second);
    }
  }
  std::map<std::int32_t, std::set<std::uint32_t>> roots;
  for (std::uint32_t f = 0; f < mesh.triangles.size(); ++f) roots[labels[f]].insert(sets.find(f));
  for (const auto& [l, count] : faces) {
    const long chi =
        static_cast<long>(vertices[l].size()) - static_cast<long>(edges[l].size()) + count;
    if (chi != 1 || roots[l].size() != 1)
      return "patch " + std::to_string(l) + " is no longer a disk";
  }
  return {};
}

Eigen::Vector3d centroid(const IndexedMesh& m, std::uint32_t f) {
  const Triangle& t = m.triangles[f];
  return (m.positions[t[0]] + m.positions[t[1]] + m.positions[t[2]]) / 3.0;
}

Eigen::Vector3d midpoint(const IndexedMesh& m, const std::vector<std::uint32_t>& chain) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (std::uint32_t v : chain) sum += m.positions[v];
  return sum / static_cast<double>(chain.size());
}

// What identifies a polyline across resolutions: its patches and its junction ends (full indices,
// each taken to the junction it merged into; loops, and polylines whose ends merged, have none).
using PolylineKey = std::tuple<std::int32_t, std::int32_t, std::int64_t, std::int64_t>;

PolylineKey key_of(const CutPolyline& line,
                   const std::function<std::int64_t(std::uint32_t)>& end_of) {
  const std::int64_t a = end_of(line.vertices.front()), b = end_of(line.vertices.back());
  if (a == b) return {line.patches[0], line.patches[1], -1, -1};
  return {line.patches[0], line.patches[1], std::min(a, b), std::max(a, b)};
}

// The junction every merged full junction ended in.
std::unordered_map<std::uint32_t, std::uint32_t> merged_into(
    const std::vector<std::array<std::uint32_t, 2>>& merges) {
  std::unordered_map<std::uint32_t, std::uint32_t> into;
  for (auto it = merges.rbegin(); it != merges.rend(); ++it) {
    const auto later = into.find((*it)[1]);
    into[(*it)[0]] = later == into.end() ? (*it)[1] : later->second;
  }
  return into;
}

}  // namespace

std::optional<std::vector<std::uint32_t>> match_polylines(
    const IndexedMesh& full_mesh, const CutGraph& full_graph,
    const std::function<std::int64_t(std::uint32_t)>& full_end, const IndexedMesh& other_mesh,
    const CutGraph& other_graph, const std::function<std::int64_t(std::uint32_t)>& other_end,
    std::vector<bool>& taken, std::string& why_not) {
  // Match by key; several polylines with one key (loops of one patch pair) go to the nearest.
  std::multimap<PolylineKey, std::uint32_t> full_by_key;
  for (std::uint32_t k = 0; k < full_graph.polylines.size(); ++k)
    full_by_key.emplace(key_of(full_graph.polylines[k], full_end), k);
  taken.assign(full_graph.polylines.size(), false);
  std::vector<std::uint32_t> full_polyline;
  for (const CutPolyline& line : other_graph.polylines) {
    const Eigen::Vector3d at = midpoint(other_mesh, line.vertices);
    const auto [first, last] = full_by_key.equal_range(key_of(line, other_end));
    std::uint32_t best = std::numeric_limits<std::uint32_t>::max();
    double best_d = std::numeric_limits<double>::infinity();
    for (auto it = first; it != last; ++it) {
      if (taken[it->second]) continue;
      const double d =
          (midpoint(full_mesh, full_graph.polylines[it->second].vertices) - at).squaredNorm();
      if (d < best_d) {
        best_d = d;
        best = it->second;
      }
    }
    if (best == std::numeric_limits<std::uint32_t>::max()) {
      why_not = "a cut between patches " + std::to_string(line.patches[0]) + " and " +
                std::to_string(line.patches[1]) + " has no counterpart";
      return std::nullopt;
    }
    taken[best] = true;
    full_polyline.push_back(best);
  }
  return full_polyline;
}

std::optional<SimulationProxy> make_simulation_proxy(const IndexedMesh& mesh_mm,
                                                     const std::vector<std::int32_t>& patch_of_face,
                                                     const CutGraph& full_graph,
                                                     std::size_t target_faces, std::string& why_not,
                                                     double min_edge_mm, bool merge_junctions) {
  LabelledDecimation coarse =
      decimate_keeping_labels(mesh_mm, patch_of_face, target_faces, min_edge_mm, merge_junctions);
  SimulationProxy proxy;
  proxy.mesh = std::move(coarse.mesh);
  proxy.patch_of_face = std::move(coarse.labels);
  proxy.source_vertex = std::move(coarse.source_vertex);
  proxy.merged_junctions = coarse.merged_junctions.size();
  for (const auto& [gone, joined] : coarse.merged_junctions) {
    const double d = (mesh_mm.positions[gone] - mesh_mm.positions[joined]).norm();
    double& closest = proxy.closest_merged_junctions_mm;
    if (closest == 0 || d < closest) closest = d;
  }
  if (std::string bad = first_non_disk_patch(proxy.mesh, proxy.patch_of_face); !bad.empty()) {
    why_not = bad + " after decimation";
    return std::nullopt;
  }
  proxy.graph = build_cut_graph(proxy.mesh, proxy.patch_of_face);
  const std::unordered_map<std::uint32_t, std::uint32_t> into =
      merged_into(coarse.merged_junctions);
  const auto full_end = [&](std::uint32_t v) -> std::int64_t {
    const auto it = into.find(v);
    return it == into.end() ? v : it->second;
  };
  const auto proxy_end = [&](std::uint32_t v) -> std::int64_t { return proxy.source_vertex[v]; };
  std::vector<bool> taken;
  std::optional<std::vector<std::uint32_t>> matched = match_polylines(
      mesh_mm, full_graph, full_end, proxy.mesh, proxy.graph, proxy_end, taken, why_not);
  if (!matched) {
    why_not += " in the decimated layout";
    return std::nullopt;
  }
  proxy.full_polyline = std::move(*matched);
  // A full polyline left without a counterpart must be one whose two junctions merged.
  for (std::uint32_t k = 0; k < full_graph.polylines.size(); ++k) {
    if (taken[k]) continue;
    const CutPolyline& line = full_graph.polylines[k];
    const bool ends_merged = full_end(line.vertices.front()) == full_end(line.vertices.back());
    if (!ends_merged || line.vertices.front() == line.vertices.back()) {
      why_not = "the cut between patches " + std::to_string(line.patches[0]) + " and " +
                std::to_string(line.patches[1]) + " vanished from the decimated layout";
      return std::nullopt;
    }
    proxy.vanished_polylines.push_back(k);
  }
  // Every full face takes the stretch of the nearest proxy face of its own patch.
  std::map<std::int32_t, std::vector<std::uint32_t>> proxy_faces_of_patch;
  for (std::uint32_t f = 0; f < proxy.mesh.triangles.size(); ++f)
    proxy_faces_of_patch[proxy.patch_of_face[f]].push_back(f);
  proxy.proxy_face_of_face.resize(mesh_mm.triangles.size());
  for (std::uint32_t f = 0; f < mesh_mm.triangles.size(); ++f) {
    const Eigen::Vector3d c = centroid(mesh_mm, f);
    double best_d = std::numeric_limits<double>::infinity();
    for (std::uint32_t g : proxy_faces_of_patch.at(patch_of_face[f])) {
      const double d = (centroid(proxy.mesh, g) - c).squaredNorm();
      if (d < best_d) {
        best_d = d;
        proxy.proxy_face_of_face[f] = g;
      }
    }
  }
  return proxy;
}

UnfoldResult lift_to_full_layout(const SimulationProxy& proxy, const CutGraph& full_graph,
                                 const UnfoldResult& proxy_result) {
  UnfoldResult full = proxy_result;
  full.kept_polylines.clear();
  full.total_cut_length_mm = 0;
  for (std::uint32_t k : proxy_result.kept_polylines)
    full.kept_polylines.push_back(proxy.full_polyline[k]);
  for (UnfoldRemoval& removal : full.removals)
    removal.polyline = proxy.full_polyline[removal.polyline];
  // A polyline the copy merged to a point stays a cut exactly when it separates two pieces.
  std::map<std::int32_t, std::int32_t> piece_of_patch;
  for (std::size_t f = 0; f < proxy.patch_of_face.size(); ++f)
    piece_of_patch[proxy.patch_of_face[f]] = proxy_result.piece_of_face[f];
  for (std::uint32_t k : proxy.vanished_polylines) {
    const auto& patches = full_graph.polylines[k].patches;
    if (piece_of_patch.at(patches[0]) != piece_of_patch.at(patches[1]))
      full.kept_polylines.push_back(k);
  }
  std::sort(full.kept_polylines.begin(), full.kept_polylines.end());
  for (std::uint32_t k : full.kept_polylines)
    full.total_cut_length_mm += full_graph.polylines[k].length_mm;
  full.initial_cut_length_mm = full_graph.total_length_mm;
  full.piece_of_face.resize(proxy.proxy_face_of_face.size());
  full.face_max_stretch.resize(proxy.proxy_face_of_face.size());
  full.face_start.assign(proxy.proxy_face_of_face.size(), 0);
  for (std::size_t f = 0; f < proxy.proxy_face_of_face.size(); ++f) {
    const std::uint32_t g = proxy.proxy_face_of_face[f];
    full.piece_of_face[f] = proxy_result.piece_of_face[g];
    full.face_max_stretch[f] = proxy_result.face_max_stretch[g];
    if (g < proxy_result.face_start.size()) full.face_start[f] = proxy_result.face_start[g];
  }
  return full;
}

}  // namespace flexcast
