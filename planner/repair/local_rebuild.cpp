#include "planner/repair/local_rebuild.h"

#include <algorithm>

#include "planner/repair/face_adjacency.h"
#include "planner/repair/hole_filling.h"
#include "planner/repair/mesh_cleanup.h"
#include "planner/repair/surface_rebuild.h"

namespace flexcast::repair {
namespace {

/// Faces in conflict and every face within `rings` vertex-rings of them.
std::vector<std::uint8_t> conflict_region(const IndexedMesh& mesh,
                                          const std::vector<std::uint8_t>& conflict, int rings) {
  std::vector<std::uint8_t> cut = conflict;
  for (int ring = 0; ring < rings; ++ring) {
    std::vector<std::uint8_t> vertex(mesh.positions.size(), 0);
    for (std::size_t f = 0; f < cut.size(); ++f)
      if (cut[f])
        for (std::uint32_t v : mesh.triangles[f]) vertex[v] = 1;
    for (std::size_t f = 0; f < cut.size(); ++f) {
      const Triangle& t = mesh.triangles[f];
      cut[f] |= vertex[t[0]] | vertex[t[1]] | vertex[t[2]];
    }
  }
  return cut;
}

/// Keeps the pieces with at least `fraction` of the largest piece's faces; returns faces dropped.
std::size_t drop_islands_in_place(IndexedMesh& mesh, std::vector<std::uint8_t>& flags,
                                  double fraction) {
  std::size_t count = 0;
  const std::vector<std::uint32_t> component = face_components(mesh, &count);
  if (count < 2) return 0;
  std::vector<std::size_t> faces(count, 0);
  for (std::uint32_t c : component) ++faces[c];
  const std::size_t largest = *std::max_element(faces.begin(), faces.end());
  std::vector<std::uint8_t> keep(component.size());
  std::size_t dropped = 0;
  for (std::size_t f = 0; f < component.size(); ++f) {
    keep[f] = static_cast<double>(faces[component[f]]) >= fraction * static_cast<double>(largest);
    dropped += !keep[f];
  }
  if (dropped) keep_faces_in_place(mesh, keep, &flags);
  return dropped;
}

bool any(const std::vector<std::uint8_t>& v) {
  return std::find(v.begin(), v.end(), 1) != v.end();
}

}  // namespace

LocalRebuildResult cut_and_patch_conflicts(IndexedMesh& mesh, std::vector<std::uint8_t>& flags,
                                           const LocalRebuildOptions& options) {
  LocalRebuildResult result;
  IndexedMesh work = mesh;
  std::vector<std::uint8_t> work_flags = flags;
  std::vector<std::uint8_t> conflict = faces_in_conflict(work);
  HoleFillOptions fill;
  fill.max_area_fraction = options.max_hole_area_fraction;
  while (any(conflict)) {
    if (result.rounds == options.max_rounds) {
      result.failure =
          "faces still meet after " + std::to_string(result.rounds) + " rounds of cutting";
      return result;
    }
    ++result.rounds;
    std::vector<std::uint8_t> keep = conflict_region(work, conflict, result.rounds - 1);
    for (std::size_t f = 0; f < keep.size(); ++f) {
      result.faces_cut += keep[f] && work_flags[f];
      keep[f] = !keep[f];
    }
    keep_faces_in_place(work, keep, &work_flags);
    split_non_manifold_vertices_in_place(work);
    drop_islands_in_place(work, work_flags, options.island_face_fraction);
    const HoleFillResult filled = fill_holes_in_place(work, &work_flags, fill);
    if (!filled.failure.empty()) {
      result.failure = filled.failure;
      return result;
    }
    result.holes_closed += filled.holes.size();
    conflict = faces_in_conflict(work);
  }
  std::size_t pieces = 0;
  face_components(work, &pieces);
  if (pieces != 1) {
    result.failure =
        "cutting the conflicts leaves " + std::to_string(pieces) + " pieces (overlapping shells)";
    return result;
  }
  result.patch_faces =
      static_cast<std::size_t>(std::count(work_flags.begin(), work_flags.end(), 0));
  result.ok = true;
  mesh = std::move(work);
  flags = std::move(work_flags);
  return result;
}

}  // namespace flexcast::repair
