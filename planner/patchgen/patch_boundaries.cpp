#include "planner/patchgen/patch_boundaries.h"

#include <algorithm>
#include <map>

namespace flexcast {

std::vector<PatchBoundary> patch_boundaries(const IndexedMesh& mesh, const FaceGraph& graph,
                                            const std::vector<std::int32_t>& labels) {
  // Edges between two patches, grouped by the (ordered) pair.
  std::map<std::pair<std::int32_t, std::int32_t>, std::vector<std::array<std::uint32_t, 2>>>
      by_pair;
  for (std::uint32_t f = 0; f < mesh.triangles.size(); ++f) {
    const Triangle& t = mesh.triangles[f];
    for (int k = 0; k < 3; ++k) {
      const std::int32_t g = graph.neighbour[f][k];
      if (g < 0 || static_cast<std::uint32_t>(g) < f || labels[g] == labels[f]) continue;
      const std::int32_t a = std::min(labels[f], labels[g]), b = std::max(labels[f], labels[g]);
      by_pair[{a, b}].push_back({t[k], t[(k + 1) % 3]});
    }
  }
  std::vector<PatchBoundary> out;
  for (auto& [pair, edges] : by_pair) {
    std::sort(edges.begin(), edges.end());
    std::map<std::uint32_t, std::vector<std::size_t>> at;
    for (std::size_t e = 0; e < edges.size(); ++e) {
      at[edges[e][0]].push_back(e);
      at[edges[e][1]].push_back(e);
    }
    std::vector<char> used(edges.size(), 0);
    auto walk = [&](std::uint32_t start, std::size_t first_edge) {
      PatchBoundary b;
      b.patches = {pair.first, pair.second};
      b.vertices.push_back(start);
      std::uint32_t v = start;
      std::size_t e = first_edge;
      for (;;) {
        used[e] = 1;
        const std::uint32_t w = edges[e][0] == v ? edges[e][1] : edges[e][0];
        b.length_mm += (mesh.positions[w] - mesh.positions[v]).norm();
        b.vertices.push_back(w);
        v = w;
        if (v == start) {
          b.closed = true;
          break;
        }
        const std::vector<std::size_t>& incident = at[v];
        if (incident.size() != 2) break;  // an end or a junction of several stretches
        const std::size_t next = used[incident[0]] ? incident[1] : incident[0];
        if (used[next]) break;
        e = next;
      }
      out.push_back(std::move(b));
    };
    for (const auto& [v, incident] : at)
      if (incident.size() != 2)
        for (std::size_t e : incident)
          if (!used[e]) walk(v, e);
    for (std::size_t e = 0; e < edges.size(); ++e)
      if (!used[e]) walk(edges[e][0], e);
  }
  return out;
}

}  // namespace flexcast
