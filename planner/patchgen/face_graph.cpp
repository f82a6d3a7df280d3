#include "planner/patchgen/face_graph.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <unordered_map>
#include <unordered_set>

#include "planner/errors.h"
#include "planner/mesh/edge_key.h"

namespace flexcast {

FaceGraph build_face_graph(const IndexedMesh& mesh) {
  const std::size_t nf = mesh.triangles.size();
  FaceGraph g;
  g.neighbour.assign(nf, {-1, -1, -1});
  g.normal.resize(nf);
  g.centroid.resize(nf);
  g.area_mm2.resize(nf);
  std::unordered_map<std::uint64_t, std::pair<std::uint32_t, int>> open;
  open.reserve(nf * 2);
  for (std::uint32_t f = 0; f < nf; ++f) {
    const Triangle& t = mesh.triangles[f];
    const Eigen::Vector3d &a = mesh.positions[t[0]], &b = mesh.positions[t[1]],
                          &c = mesh.positions[t[2]];
    const Eigen::Vector3d n = (b - a).cross(c - a);
    g.area_mm2[f] = 0.5 * n.norm();
    g.normal[f] = n.norm() > 0 ? Eigen::Vector3d(n.normalized()) : Eigen::Vector3d::UnitZ();
    g.centroid[f] = (a + b + c) / 3.0;
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t u = t[k], v = t[(k + 1) % 3];
      const std::uint64_t key = edge_key(u, v);
      auto [it, inserted] = open.try_emplace(key, f, k);
      if (inserted) continue;
      const auto [other, ok] = it->second;
      if (other == UINT32_MAX || g.neighbour[other][ok] != -1)
        throw InvalidMesh("edge (" + std::to_string(u) + ", " + std::to_string(v) + ") of face " +
                          std::to_string(f) +
                          " has more than two faces; run flexmold check and repair the mesh");
      g.neighbour[other][ok] = static_cast<std::int32_t>(f);
      g.neighbour[f][k] = static_cast<std::int32_t>(other);
      it->second = {UINT32_MAX, 0};
    }
  }
  return g;
}

std::vector<std::uint32_t> faces_labelled(const std::vector<std::int32_t>& labels,
                                          std::int32_t label) {
  std::vector<std::uint32_t> out;
  for (std::uint32_t f = 0; f < labels.size(); ++f)
    if (labels[f] == label) out.push_back(f);
  return out;
}

bool is_topological_disk(const IndexedMesh& mesh, const FaceGraph& graph,
                         const std::vector<std::uint32_t>& faces) {
  if (faces.empty()) return false;
  std::unordered_set<std::uint32_t> inside(faces.begin(), faces.end());
  // Edge-connected?
  std::vector<std::uint32_t> stack{faces.front()};
  std::unordered_set<std::uint32_t> seen{faces.front()};
  while (!stack.empty()) {
    const std::uint32_t f = stack.back();
    stack.pop_back();
    for (std::int32_t g : graph.neighbour[f])
      if (g >= 0 && inside.count(g) && seen.insert(g).second) stack.push_back(g);
  }
  if (seen.size() != faces.size()) return false;
  // Euler characteristic and one fan per vertex: a vertex with m patch faces around it needs
  // at least m − 1 inner edges at it (m on a closed fan).
  std::unordered_map<std::uint32_t, std::pair<int, int>> corners_and_inner_edges;
  std::size_t edges_twice_inner = 0, boundary_edges = 0;
  for (std::uint32_t f : faces) {
    const Triangle& t = mesh.triangles[f];
    for (int k = 0; k < 3; ++k) {
      ++corners_and_inner_edges[t[k]].first;
      const std::int32_t g = graph.neighbour[f][k];
      if (g >= 0 && inside.count(g)) {
        ++edges_twice_inner;
        ++corners_and_inner_edges[t[k]].second;  // each inner edge is seen from both faces:
      } else {                                   // count it once per endpoint over the two sides
        ++boundary_edges;
      }
    }
  }
  const long long v = static_cast<long long>(corners_and_inner_edges.size());
  const long long e = static_cast<long long>(edges_twice_inner / 2 + boundary_edges);
  const long long f = static_cast<long long>(faces.size());
  if (v - e + f != 1) return false;
  for (const auto& [vertex, counts] : corners_and_inner_edges)
    if (counts.second < counts.first - 1) return false;
  return true;
}

bool is_topological_disk(const IndexedMesh& mesh, const FaceGraph& graph,
                         const std::vector<std::int32_t>& labels, std::int32_t label) {
  return is_topological_disk(mesh, graph, faces_labelled(labels, label));
}

}  // namespace flexcast

#include <limits>
#include <queue>

namespace flexcast {
namespace {

using QueueItem = std::pair<double, std::uint32_t>;
using MinQueue = std::priority_queue<QueueItem, std::vector<QueueItem>, std::greater<>>;

void relax_from(const FaceGraph& graph, MinQueue& queue, std::vector<double>& dist,
                std::vector<std::int32_t>& nearest, const std::vector<char>& allowed) {
  while (!queue.empty()) {
    const auto [d, f] = queue.top();
    queue.pop();
    if (d > dist[f]) continue;
    for (std::int32_t g : graph.neighbour[f]) {
      if (g < 0 || (!allowed.empty() && !allowed[g])) continue;
      const double nd = d + (graph.centroid[f] - graph.centroid[g]).norm();
      if (nd < dist[g]) {
        dist[g] = nd;
        nearest[g] = nearest[f];
        queue.push({nd, static_cast<std::uint32_t>(g)});
      }
    }
  }
}

}  // namespace

DualDistanceResult dual_distance(const FaceGraph& graph, const std::vector<std::uint32_t>& seeds,
                                 const std::vector<char>& allowed) {
  DualDistanceResult r;
  r.distance_mm.assign(graph.neighbour.size(), std::numeric_limits<double>::infinity());
  r.nearest.assign(graph.neighbour.size(), -1);
  MinQueue queue;
  for (std::size_t s = 0; s < seeds.size(); ++s) {
    r.distance_mm[seeds[s]] = 0;
    r.nearest[seeds[s]] = static_cast<std::int32_t>(s);
    queue.push({0.0, seeds[s]});
  }
  relax_from(graph, queue, r.distance_mm, r.nearest, allowed);
  return r;
}

std::vector<std::uint32_t> farthest_face_seeds(const FaceGraph& graph, std::size_t count,
                                               const std::vector<char>& allowed) {
  const std::size_t nf = graph.neighbour.size();
  std::vector<std::uint32_t> seeds;
  std::uint32_t first = 0;
  while (first < nf && !allowed.empty() && !allowed[first]) ++first;
  if (first >= nf || count == 0) return seeds;
  std::vector<double> dist(nf, std::numeric_limits<double>::infinity());
  std::vector<std::int32_t> nearest(nf, -1);
  std::uint32_t next = first;
  while (seeds.size() < count) {
    seeds.push_back(next);
    dist[next] = 0;
    nearest[next] = static_cast<std::int32_t>(seeds.size() - 1);
    MinQueue queue;
    queue.push({0.0, next});
    relax_from(graph, queue, dist, nearest, allowed);  // pruned: only where the new seed is nearer
    double far = -1;
    for (std::uint32_t f = 0; f < nf; ++f)
      if ((allowed.empty() || allowed[f]) && dist[f] > far && std::isfinite(dist[f])) {
        far = dist[f];
        next = f;
      }
    if (far <= 0) break;
  }
  return seeds;
}

}  // namespace flexcast
