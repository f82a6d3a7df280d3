#pragma once
// Repairs self-intersections where they are, keeping the valid input's own triangles everywhere
// else: the faces in conflict (an intersection or no area) are cut out, the fans this leaves
// pinched are split, islands cut loose are dropped, and the holes are closed with least-area
// patches; repeated with a ring of neighbours more each round while patches still meet
// something. Nothing the cut does not touch moves, so the deviation on the valid input is zero
// there and the face count stays near the input's. It cannot unite shells that overlap (cutting
// leaves two pieces): the caller then falls back to the level-set rebuild.
//
//   conflicts ─► cut them and k - 1 rings ─► split pinched fans ─► drop islands ─► close holes ─┐
//       ▲                                                                                    │
//       └──────────────────── while a face is in conflict (k = 1, 2, 3, ...) ◄───────────────┘

#include <cstdint>
#include <string>
#include <vector>

#include "planner/mesh/indexed_mesh.h"

namespace flexcast::repair {

/// Options of cut_and_patch_conflicts.
struct LocalRebuildOptions {
  int max_rounds = 4;                   ///< rounds; round k also cuts k - 1 rings of neighbours
  double max_hole_area_fraction = 0.1;  ///< a patch larger than this fraction of the area fails
  double island_face_fraction = 0.01;   ///< pieces cut loose with fewer faces (vs the largest) go
};

/// What cut_and_patch_conflicts did; `ok` when no face is left in conflict and nothing is open.
struct LocalRebuildResult {
  bool ok = false;               ///< the mesh is closed and free of conflicts
  int rounds = 0;                ///< rounds run
  std::size_t faces_cut = 0;     ///< input faces removed in all (patches not counted)
  std::size_t patch_faces = 0;   ///< patch faces in the result
  std::size_t holes_closed = 0;  ///< holes the cuts left, closed
  std::string failure;           ///< why it stopped, when not ok
};

/// Cuts out and patches the conflicts of a closed, consistently oriented mesh in place; `flags`
/// (one per face) follows the kept faces and is 0 for patches. On failure the mesh is unchanged.
LocalRebuildResult cut_and_patch_conflicts(IndexedMesh& mesh, std::vector<std::uint8_t>& flags,
                                           const LocalRebuildOptions& options = {});

}  // namespace flexcast::repair
