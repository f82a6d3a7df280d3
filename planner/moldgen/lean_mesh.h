#pragma once
// Lean mold meshes (issue 18): the contoured mold has a triangle per half voxel of surface,
// millions of them on flat and gently curved wall. Edge collapses (OpenMesh's decimater, a vertex
// goes into a neighbour and every vertex left is one of the full mesh's) run cheapest first by
// area-weighted error quadrics, and a collapse is refused when the mean squared distance of the
// surface it merged from the kept vertex exceeds the error bound squared (over a quarter of the
// bound at vertices marked fine: the cut slots, pegs and sockets keep their detail), when a vertex
// of the full mesh that went would lie farther than the bound from the faces now covering it
// (OpenMesh's Hausdorff module), when a face
// normal would turn by more than 45 degrees, or when a face would get thinner than 1:20. The
// topology stays that of the full mesh: closed and manifold in, closed and manifold out.

#include <cstdint>
#include <vector>

#include "planner/mesh/indexed_mesh.h"

namespace flexcast {

/// Options of make_lean_mesh; lengths in millimetres.
struct LeanMeshOptions {
  double max_error_mm = 0.04;  ///< error bound on the flat and curved wall (0: no decimation)
  double fine_error_fraction = 0.25;  ///< of that bound at vertices marked fine
  double max_normal_turn_deg = 45.0;  ///< no face normal turns more in one collapse
  double max_aspect_ratio = 20.0;     ///< longest edge over height, at most
};

/// What make_lean_mesh made.
struct LeanMeshResult {
  IndexedMesh mesh;              ///< the lean mesh, same frame and units
  std::size_t faces_before = 0;  ///< faces of the full mesh
  double seconds = 0;            ///< wall time
};

/// Decimates the closed manifold `mesh_mm` within the error bound; `fine` (one flag per vertex,
/// or empty) marks vertices whose surroundings keep the finer bound. InvalidMesh when the mesh is
/// not manifold (a face OpenMesh cannot add), naming the face.
LeanMeshResult make_lean_mesh(const IndexedMesh& mesh_mm, const std::vector<char>& fine,
                              const LeanMeshOptions& options = {});

}  // namespace flexcast
