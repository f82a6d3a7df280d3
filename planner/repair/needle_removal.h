#pragma once
// Degenerate and needle triangles of a manifold mesh, removed by moving no vertex: a triangle
// with one short edge loses it to an edge collapse onto one of its ends, a flat "cap" (an angle
// near 180°) has its long edge flipped. A move is taken only if no face turns by more than a
// limit and the mesh stays manifold.

#include <cstdint>
#include <vector>

#include "planner/mesh/indexed_mesh.h"

namespace flexcast::repair {

/// Options of remove_needles_in_place.
struct NeedleOptions {
  double min_angle_deg = 1.0;  ///< triangles with a smaller angle are needles (as in check)
  double max_normal_turn_deg =
      30.0;        ///< a collapse or flip may turn a neighbour's normal this much
  int passes = 6;  ///< sweeps over the mesh
};

/// What remove_needles_in_place did.
struct NeedleResult {
  bool applied = false;       ///< false when the mesh is not manifold (then it is untouched)
  std::size_t collapsed = 0;  ///< edges collapsed
  std::size_t flipped = 0;    ///< edges flipped
  std::size_t remaining = 0;  ///< needle or degenerate faces left
};

/// Removes needle and degenerate triangles in place; `flags` (one per face, may be null) follows
/// the faces (a flipped pair takes the first face's flag).
NeedleResult remove_needles_in_place(IndexedMesh& mesh, std::vector<std::uint8_t>* flags,
                                     const NeedleOptions& options = {});

/// Faces with an angle under `min_angle_deg` or no area.
std::size_t count_needles(const IndexedMesh& mesh, double min_angle_deg);

}  // namespace flexcast::repair
