#pragma once
// Rebuilds a surface that local fixes cannot make valid (self-intersections, pieces to unite,
// sheets on an edge): the signed distance field of the mesh (OpenVDB, through the mold stage's
// DistanceField) is contoured at zero, which keeps the union of what the mesh encloses; crumbs
// of the contour are dropped; every contour vertex near a valid input face is moved onto it
// (unless that makes faces intersect); and the result is decimated towards a face budget within
// the deviation tolerance.
//
//   mesh ─► distance field ─► zero contour ─► drop crumbs ─► snap to valid input ─► decimate
//                                                 (undo snaps that make faces meet; keep the
//                                                  undecimated mesh if decimation does)

#include <cstdint>
#include <string>
#include <vector>

#include "planner/mesh/indexed_mesh.h"

namespace flexcast::repair {

/// Options of rebuild_surface.
struct RebuildOptions {
  double voxel_mm = 0.2;         ///< level-set voxel edge
  double tolerance_mm = 0.05;    ///< decimation keeps removed vertices this close
  std::size_t target_faces = 0;  ///< face budget of the result (0: no decimation)
  double crumb_volume_fraction =
      0.01;  ///< contour pieces under this fraction of the largest are dropped
};

/// The rebuilt surface and what each step did.
struct RebuildResult {
  IndexedMesh mesh;                    ///< closed, outward, manifold result (mm)
  std::size_t contour_faces = 0;       ///< faces of the zero contour
  std::size_t crumbs_dropped = 0;      ///< small contour pieces removed
  std::size_t pieces = 0;              ///< pieces left (1 when the result is one solid)
  std::size_t snapped_vertices = 0;    ///< vertices moved onto the input
  std::size_t unsnapped_vertices = 0;  ///< snaps undone because faces would meet
  bool decimated = false;              ///< the decimated mesh was kept
};

/// Rebuilds `mesh_mm`; `valid_face` (one per face) marks faces the result may snap onto.
RebuildResult rebuild_surface(const IndexedMesh& mesh_mm,
                              const std::vector<std::uint8_t>& valid_face,
                              const RebuildOptions& options);

/// Faces that intersect another face or have no area; the exact test of `flexmold check`.
std::vector<std::uint8_t> faces_in_conflict(const IndexedMesh& mesh);

}  // namespace flexcast::repair
