#include "planner/repair/surface_rebuild.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "planner/check/self_intersection.h"
#include "planner/geometry/exact_predicates.h"
#include "planner/moldgen/distance_field.h"
#include "planner/repair/budget_decimation.h"
#include "planner/repair/closest_triangle.h"
#include "planner/repair/component_filter.h"
#include "planner/repair/face_adjacency.h"

namespace flexcast::repair {
namespace {

std::vector<std::uint8_t> degenerate_faces(const IndexedMesh& mesh) {
  std::vector<std::uint8_t> flat(mesh.triangles.size(), 0);
  tbb::parallel_for(std::size_t(0), mesh.triangles.size(), [&](std::size_t f) {
    const Triangle& t = mesh.triangles[f];
    flat[f] = t[0] == t[1] || t[1] == t[2] || t[0] == t[2] ||
              collinear(mesh.positions[t[0]], mesh.positions[t[1]], mesh.positions[t[2]]);
  });
  return flat;
}

// Moves contour vertices onto the nearest valid input face when it is within a voxel and on
// the field's zero level (not a face buried inside another shell). Returns the moved vertices.
std::vector<std::uint8_t> snap_to_input(IndexedMesh& contour, const IndexedMesh& input,
                                        const std::vector<std::uint8_t>& valid,
                                        const DistanceField& field) {
  const double h = field.voxel_mm();
  const ClosestTriangleGrid grid(input, std::max(mean_edge_length_mm(input), 2 * h));
  std::vector<std::uint8_t> moved(contour.positions.size(), 0);
  tbb::parallel_for(std::size_t(0), contour.positions.size(), [&](std::size_t v) {
    const ClosestHit hit = grid.closest(contour.positions[v], h);
    if (hit.face == UINT32_MAX || !valid[hit.face]) return;
    if (std::fabs(field.signed_distance_mm(hit.point)) > 0.5 * h) return;
    contour.positions[v] = hit.point;
    moved[v] = 1;
  });
  return moved;
}

// Puts back the contour position of every moved vertex of a face in conflict (an intersection
// or no area), a few rounds; returns how many were put back, or SIZE_MAX if a conflict remains.
std::size_t undo_conflicting_snaps(BudgetDecimation& coarse, const IndexedMesh& contour,
                                   std::vector<std::uint8_t>& moved) {
  std::size_t undone = 0;
  for (int round = 0; round < 6; ++round) {
    const std::vector<std::uint8_t> conflict = faces_in_conflict(coarse.mesh);
    if (std::find(conflict.begin(), conflict.end(), 1) == conflict.end()) return undone;
    std::size_t now = 0;
    for (std::size_t f = 0; f < conflict.size(); ++f)
      if (conflict[f])
        for (std::uint32_t v : coarse.mesh.triangles[f])
          if (const std::uint32_t source = coarse.source_vertex[v]; moved[source]) {
            coarse.mesh.positions[v] = contour.positions[source];
            moved[source] = 0;
            ++now;
          }
    if (!now) break;
    undone += now;
  }
  return SIZE_MAX;
}

}  // namespace

std::vector<std::uint8_t> faces_in_conflict(const IndexedMesh& mesh) {
  std::vector<std::uint8_t> conflict = degenerate_faces(mesh);
  const std::vector<bool> skip(conflict.begin(), conflict.end());
  SelfIntersectionOptions options;
  options.max_pairs_kept = SIZE_MAX;
  for (const auto& [i, j] : find_self_intersections(mesh, skip, options).pairs)
    conflict[i] = conflict[j] = 1;
  return conflict;
}

RebuildResult rebuild_surface(const IndexedMesh& mesh_mm,
                              const std::vector<std::uint8_t>& valid_face,
                              const RebuildOptions& options) {
  RebuildResult result;
  const double h = options.voxel_mm;
  const DistanceField field(mesh_mm, h, 3 * h, 3 * h);
  IndexedMesh contour = field.zero_surface();
  result.contour_faces = contour.triangles.size();
  const DebrisReport crumbs = drop_debris_in_place(contour, options.crumb_volume_fraction, nullptr);
  result.crumbs_dropped = crumbs.dropped;
  result.pieces = crumbs.components - crumbs.dropped;
  if (result.pieces > 1) {  // pieces that stay apart: no point in snapping and decimating them
    result.mesh = std::move(contour);
    return result;
  }
  IndexedMesh snapped = contour;
  std::vector<std::uint8_t> moved = snap_to_input(snapped, mesh_mm, valid_face, field);
  // Decimate first (the exact intersection test is slow on the contour's coplanar faces), then
  // undo the snaps that make faces meet; failing that, decimate the unsnapped contour.
  BudgetDecimationOptions decimation;
  decimation.target_faces = options.target_faces ? options.target_faces : snapped.triangles.size();
  decimation.tolerance_mm = options.tolerance_mm;
  BudgetDecimation coarse = decimate_within_tolerance(snapped, decimation);
  result.unsnapped_vertices = undo_conflicting_snaps(coarse, contour, moved);
  if (result.unsnapped_vertices == SIZE_MAX) {
    coarse = decimate_within_tolerance(contour, decimation);
    std::fill(moved.begin(), moved.end(), 0);
    result.unsnapped_vertices = 0;
  }
  result.snapped_vertices = static_cast<std::size_t>(std::count(moved.begin(), moved.end(), 1));
  result.decimated = coarse.mesh.triangles.size() < contour.triangles.size();
  result.mesh = std::move(coarse.mesh);
  return result;
}

}  // namespace flexcast::repair
