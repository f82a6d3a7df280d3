#pragma once
// The candidate cuts χ_ij of a patch layout: the polylines along mesh edges shared by two patches,
// one per connected stretch of their common border (open chains between junctions, or loops).

#include <array>
#include <cstdint>
#include <vector>

#include "planner/mesh/indexed_mesh.h"
#include "planner/patchgen/face_graph.h"

namespace flexcast {

/// One polyline between two patches.
struct PatchBoundary {
  std::array<std::int32_t, 2> patches{-1, -1};  ///< the two patches, smaller label first
  std::vector<std::uint32_t> vertices;  ///< mesh vertices along it (first == last if closed)
  bool closed = false;                  ///< true for a loop
  double length_mm = 0;                 ///< polyline length
};

/// Every boundary polyline of `labels`, ordered by patch pair, then by first vertex.
std::vector<PatchBoundary> patch_boundaries(const IndexedMesh& mesh, const FaceGraph& graph,
                                            const std::vector<std::int32_t>& labels);

}  // namespace flexcast
