#pragma once
// Patch layouts built in code for the Unfolder's tests (PatchGen's are tested on their own).

#include <array>
#include <cstdint>
#include <vector>

#include "planner/mesh/indexed_mesh.h"
#include "planner/unfolder/cut_graph.h"

namespace flexcast::testing {

/// Patch of every face of `mesh`: the nearest of `count` directions (spherical Fibonacci) to the
/// face centre seen from the mesh centre — compact patches on round shapes.
std::vector<std::int32_t> direction_patches(const IndexedMesh& mesh, int count);

/// Patch of every face: `label_of_direction` of the nearest of `directions` (unit vectors) to the
/// face centre seen from the mesh centre.
std::vector<std::int32_t> nearest_direction_patches(
    const IndexedMesh& mesh, const std::vector<Eigen::Vector3d>& directions,
    const std::vector<std::int32_t>& label_of_direction);

/// Four patches around the north pole of a sphere and one below. Patches 1 and 3 sit
/// `closer_deg` nearer the pole, so they share a border of about 2 × radius × closer through it,
/// between the junctions (0, 1, 3) and (1, 2, 3) (at 1.8° on a 40 mm sphere, 2.5 mm). `pinch`
/// gives patch 2 the label of patch 0, so that both junctions are (0, 1, 3).
std::vector<std::int32_t> close_junction_patches(const IndexedMesh& sphere, bool pinch,
                                                 double closer_deg = 1.8);

/// Index of the first polyline of `graph` between `patches` (i < j); graph.polylines.size() if
/// there is none.
std::uint32_t polyline_between(const CutGraph& graph, std::array<std::int32_t, 2> patches);

/// Patch of every face of make_torus(..., ring, tube): a `ring_sectors` × `tube_sectors` grid.
std::vector<std::int32_t> torus_grid_patches(int ring, int tube, int ring_sectors,
                                             int tube_sectors);

/// Genus of a mesh with boundary (one component): (2 - V + E - F - boundary loops) / 2.
int genus_with_boundary(const IndexedMesh& mesh);

}  // namespace flexcast::testing
