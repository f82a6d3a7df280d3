#include "layout/patchgen.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "errors.h"
#include "layout/face_graph.h"
#include "layout/patch_topology.h"
#include "layout/surface_partition.h"
#include "simulation/mold_piece.h"

namespace flexcast {

PatchGenResult run_patchgen(const IndexedMesh& mesh_mm, const PatchGenOptions& options, const ExtractionCast* cast) {
  if (mesh_mm.triangles.empty()) throw InvalidMesh("the mesh has no faces");
  const FaceGraph graph = build_face_graph(mesh_mm);
  std::size_t open_edges = 0;
  std::int64_t example = -1;
  for (std::size_t f = 0; f < graph.neighbour.size(); ++f)
    for (std::int32_t g : graph.neighbour[f])
      if (g < 0) {
        ++open_edges;
        if (example < 0) example = static_cast<std::int64_t>(f);
      }
  if (open_edges)
    throw InvalidMesh("the mesh is not closed: " + std::to_string(open_edges) + " boundary edges (e.g. on face " +
                      std::to_string(example) + "); a cast needs a watertight surface, run flexmold check");
  PatchGenResult result;
  SurfacePartitionOptions partition;
  partition.regions = options.patches > 0
                          ? options.patches
                          : std::max<std::size_t>(16, static_cast<std::size_t>(std::lround(mesh_mm.triangles.size() * 300.0 / 200000.0)));
  partition.iterations = options.iterations;
  SurfacePartition p = options.method == PatchLayoutMethod::kVsa ? partition_vsa(mesh_mm, graph, partition)
                                                                 : partition_voronoi(mesh_mm, graph, partition);
  result.initial_regions = p.regions;
  std::vector<std::int32_t> labels = std::move(p.region_of_face);
  result.splits = split_into_disks_in_place(mesh_mm, graph, labels);
  result.merges = merge_similar_patches_in_place(mesh_mm, graph, labels, options.merge_angle_rad);
  result.splits += split_into_disks_in_place(mesh_mm, graph, labels);
  result.patches = label_count(labels);
  result.patch_of_face = std::move(labels);
  result.boundaries = patch_boundaries(mesh_mm, graph, result.patch_of_face);
  result.face_max_stretch.assign(mesh_mm.triangles.size(), 1.0);
  if (!options.check_removable) return result;

  std::unique_ptr<ExtractionCast> own;
  if (!cast) {
    own = std::make_unique<ExtractionCast>(mesh_mm);
    cast = own.get();
  }
  // Simulate every patch; split those that do not come off with low stretch and try the halves,
  // for at most `refinement_rounds` rounds (the seed needs every initial patch removable).
  std::vector<PatchRemovability> removability;
  std::vector<std::vector<double>> stretch;
  std::vector<char> fresh(result.patches, 1);
  for (int round = 0;; ++round) {
    std::vector<std::vector<std::uint32_t>> members(result.patches);
    for (std::uint32_t f = 0; f < result.patch_of_face.size(); ++f) members[result.patch_of_face[f]].push_back(f);
    removability.resize(result.patches);
    stretch.resize(result.patches);
    fresh.resize(result.patches, 1);
    tbb::parallel_for(std::size_t{0}, result.patches, [&](std::size_t patch) {
      if (!fresh[patch]) return;
      const MoldPiece piece = make_mold_piece(mesh_mm, members[patch]);
      const ExtractionResult r = simulate_extraction(*cast, piece.mesh, options.extraction);
      removability[patch] = {r.status, r.max_principal_stretch, r.steps};
      stretch[patch] = r.face_max_stretch;
    });
    std::fill(fresh.begin(), fresh.end(), 0);
    if (round >= options.refinement_rounds) break;
    std::size_t split = 0;
    for (std::size_t patch = 0; patch < removability.size(); ++patch) {
      const PatchRemovability& r = removability[patch];
      if ((r.status == ExtractionStatus::kExtracted && r.max_stretch <= options.stretch_limit) ||
          members[patch].size() < options.min_split_faces)
        continue;
      const std::int32_t added = split_patch_in_two_in_place(graph, result.patch_of_face, static_cast<std::int32_t>(patch));
      if (added < 0) continue;
      fresh[patch] = 1;
      fresh.resize(added + 1, 1);
      ++split;
    }
    if (!split) break;
    result.refinement_splits += split;
    result.patches = label_count(result.patch_of_face);
    // Halves of a disk may not be disks; split those too and simulate the new pieces.
    const std::size_t before = result.patches;
    result.splits += split_into_disks_in_place(mesh_mm, graph, result.patch_of_face);
    result.patches = label_count(result.patch_of_face);
    fresh.resize(result.patches, 1);
    if (result.patches != before) std::fill(fresh.begin(), fresh.end(), 1);
  }
  result.boundaries = patch_boundaries(mesh_mm, graph, result.patch_of_face);
  result.removability = std::move(removability);
  std::vector<std::vector<std::uint32_t>> members(result.patches);
  for (std::uint32_t f = 0; f < result.patch_of_face.size(); ++f) members[result.patch_of_face[f]].push_back(f);
  for (std::size_t patch = 0; patch < result.patches; ++patch) {
    const PatchRemovability& r = result.removability[patch];
    for (std::size_t i = 0; i < members[patch].size(); ++i) result.face_max_stretch[members[patch][i]] = stretch[patch][i];
    if (r.max_stretch > result.worst_stretch || result.worst_patch < 0) {
      result.worst_stretch = r.max_stretch;
      result.worst_patch = static_cast<std::int32_t>(patch);
    }
    if (r.status != ExtractionStatus::kExtracted || r.max_stretch > options.stretch_limit) ++result.not_removable;
  }
  return result;
}

CutLayout patch_cut_layout(const IndexedMesh& mesh_mm, const PatchGenResult& result, const PatchGenOptions& options) {
  CutLayout layout;
  layout.mesh = mesh_fingerprint(mesh_mm);
  for (const PatchBoundary& b : result.boundaries) {
    Cut cut;
    cut.id = static_cast<std::uint32_t>(layout.cuts.size());
    cut.patches = b.patches;
    cut.vertices = b.vertices;
    for (std::uint32_t v : b.vertices) cut.points_mm.push_back(mesh_mm.positions[v]);
    cut.length_mm = b.length_mm;
    layout.total_cut_length_mm += b.length_mm;
    layout.cuts.push_back(std::move(cut));
  }
  layout.piece_of_face = result.patch_of_face;
  layout.pieces = result.patches;
  layout.initial_patches = result.patches;
  layout.max_stretch = result.removability.empty() ? 0 : result.worst_stretch;
  layout.max_stretch_limit = options.stretch_limit;
  if (!result.removability.empty()) layout.face_max_stretch = result.face_max_stretch;
  layout.feasible = result.not_removable == 0 && layout.max_stretch <= layout.max_stretch_limit;
  layout.tortuosity = cut_tortuosity(layout.cuts);
  return layout;
}

}  // namespace flexcast
