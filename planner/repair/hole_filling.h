#pragma once
// Closes the holes of an oriented mesh: each boundary loop is triangulated with the least total
// area (dynamic programming over the loop, Liepa 2003 without the fairing), refusing triangles
// with an angle under a limit; very long loops are closed with a fan around their centre. The
// new faces are appended, so existing faces keep their indices.

#include <cstdint>
#include <string>
#include <vector>

#include "planner/mesh/indexed_mesh.h"

namespace flexcast::repair {

/// Options of fill_holes_in_place.
struct HoleFillOptions {
  double max_area_fraction =
      0.3;  ///< a hole whose patch exceeds this fraction of the surface area is refused
  std::size_t max_loop_for_dp =
      300;                     ///< longer loops get a centre fan (the DP is cubic in the length)
  double min_angle_deg = 1.0;  ///< patch triangles with a smaller angle are avoided
};

/// One hole and its patch.
struct HoleReport {
  std::size_t boundary_edges = 0;  ///< edges around it
  double perimeter_mm = 0;         ///< length of its boundary
  double span_mm = 0;              ///< largest distance between two of its boundary vertices
  double area_mm2 = 0;             ///< area of the patch that closes it
};

/// What fill_holes_in_place did; `failure` is non-empty when a hole could not be closed.
struct HoleFillResult {
  std::vector<HoleReport> holes;  ///< every hole found, closed or not
  std::size_t added_faces = 0;    ///< patch triangles appended
  std::string failure;  ///< why a hole was left open (too large, boundary touching itself)
};

/// Closes every hole of a consistently oriented mesh whose vertices each have one fan; appends
/// the patches (flags 0 for their faces in `flags`, which may be null). Leaves the mesh untouched
/// and says why in `failure` when a hole is too large or a boundary touches itself.
HoleFillResult fill_holes_in_place(IndexedMesh& mesh, std::vector<std::uint8_t>* flags,
                                   const HoleFillOptions& options = {});

}  // namespace flexcast::repair
