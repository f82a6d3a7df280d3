#pragma once
// A cut layout made straight from a CutGraph, every polyline a cut along its staircase of mesh
// edges: what the smoothing tests (unfolder) and the smooth-cut mold tests (moldgen) start from.

#include <cstdint>
#include <utility>
#include <vector>

#include "planner/io/cut_layout.h"
#include "planner/mesh/indexed_mesh.h"
#include "planner/unfolder/cut_graph.h"

namespace flexcast::testing {

/// The `pieces`-piece layout of `labels` on `mesh` whose cuts are every polyline of `graph` as its
/// staircase of mesh edges, and the indices of the kept polylines (all of them), as
/// use_smooth_cuts takes them.
inline std::pair<CutLayout, std::vector<std::uint32_t>> staircase_layout(
    const IndexedMesh& mesh, const std::vector<std::int32_t>& labels, const CutGraph& graph,
    std::size_t pieces) {
  CutLayout layout;
  layout.mesh_file = "in-code";
  layout.mesh = mesh_fingerprint(mesh);
  layout.piece_of_face = labels;
  layout.pieces = pieces;
  std::vector<std::uint32_t> kept;
  for (std::uint32_t k = 0; k < graph.polylines.size(); ++k) {
    Cut cut;
    cut.id = k;
    cut.patches = graph.polylines[k].patches;
    cut.vertices = graph.polylines[k].vertices;
    for (std::uint32_t v : cut.vertices) cut.points_mm.push_back(mesh.positions[v]);
    cut.length_mm = graph.polylines[k].length_mm;
    layout.cuts.push_back(cut);
    kept.push_back(k);
  }
  return {layout, kept};
}

}  // namespace flexcast::testing
