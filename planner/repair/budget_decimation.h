#pragma once
// Coarsening of a rebuilt surface back towards a face budget without leaving a tolerance:
// OpenMesh's decimater collapses edges onto an end (no new positions) in order of quadric
// error, and takes a collapse only if the kept vertex stays within the tolerance of every plane
// of the faces merged into it (quadric error under tolerance squared), no normal turns by more
// than a limit and no triangle gets thinner than an aspect ratio. (OpenMesh's Hausdorff module
// bounds the distance exactly but re-tests every removed point per collapse: minutes on a
// million faces.)

#include <cstddef>
#include <cstdint>
#include <vector>

#include "planner/mesh/indexed_mesh.h"

namespace flexcast::repair {

/// Options of decimate_within_tolerance.
struct BudgetDecimationOptions {
  std::size_t target_faces = 0;  ///< stop at this many faces (or when no collapse is allowed)
  double tolerance_mm = 0.05;    ///< the kept vertex stays this close to every merged face's plane
  double max_normal_turn_deg = 45;  ///< normals may turn this much in one collapse
  double max_aspect_ratio = 6;      ///< thinnest triangle allowed (longest edge over its height)
};

/// A decimated mesh and where its vertices came from.
struct BudgetDecimation {
  IndexedMesh mesh;                          ///< the coarse mesh
  std::vector<std::uint32_t> source_vertex;  ///< input index of every coarse vertex
};

/// Decimates a closed manifold mesh; returns it unchanged if it is not manifold.
BudgetDecimation decimate_within_tolerance(const IndexedMesh& mesh_mm,
                                           const BudgetDecimationOptions& options);

}  // namespace flexcast::repair
