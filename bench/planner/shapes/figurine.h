#pragma once
// A procedural family of figurines for the Unfolder (issue 25): smooth unions of ellipsoids and
// capsules (a body, a head, legs, arms bent back towards the body, horns, a tail), meshed from
// their signed distance with OpenVDB. The parameters that make molds hard can be swept: limb
// count, bend, gap to the body, thickness. The same seed always gives the same mesh.

#include <cstdint>
#include <string>

#include "planner/mesh/indexed_mesh.h"

namespace flexcast::shapes {

/// The parameters of one figurine; lengths in millimetres.
struct FigurineParams {
  bool quadruped = true;      ///< four legs under a horizontal body, else two legs and arms
  int arms = 0;               ///< biped only: 0..2 arms bent back towards the body
  int horns = 0;              ///< 0..2 curved horns on the head
  bool tail = false;          ///< a tail curving back along the body
  double limb_radius_mm = 5;  ///< thickness of legs and arms
  double bend = 0.5;          ///< 0 straight limbs .. 1 strongly bent knees, elbows and tail
  double gap_mm = 3;     ///< clearance of a hand or the tail tip from the body (> smooth_mm / 2)
  double smooth_mm = 3;  ///< blend radius where parts meet
};

/// The figurine of `seed`: every parameter drawn from its range.
FigurineParams random_figurine(std::uint64_t seed);

/// One line describing the parameters, e.g. "quadruped, 0 arms, 2 horns, tail, limb 4.8 mm, ...".
std::string describe(const FigurineParams& params);

/// Meshes the figurine at `voxel_mm` (closed, manifold, outward, in millimetres, standing on z =
/// 0).
IndexedMesh make_figurine(const FigurineParams& params, double voxel_mm = 0.8);

}  // namespace flexcast::shapes
