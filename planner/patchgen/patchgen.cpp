#include "planner/patchgen/patchgen.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "planner/errors.h"
#include "planner/extraction/mold_piece.h"
#include "planner/patchgen/face_graph.h"
#include "planner/patchgen/patch_topology.h"
#include "planner/patchgen/surface_partition.h"

namespace flexcast {

namespace {

void require_closed(const FaceGraph& graph) {
  std::size_t open_edges = 0;
  std::int64_t example = -1;
  for (std::size_t f = 0; f < graph.neighbour.size(); ++f)
    for (std::int32_t g : graph.neighbour[f])
      if (g < 0) {
        ++open_edges;
        if (example < 0) example = static_cast<std::int64_t>(f);
      }
  if (open_edges)
    throw InvalidMesh("the mesh is not closed: " + std::to_string(open_edges) +
                      " boundary edges (e.g. on face " + std::to_string(example) +
                      "); a cast needs a watertight surface, run flexmold check");
}

std::vector<std::vector<std::uint32_t>> faces_of_patches(const std::vector<std::int32_t>& labels,
                                                         std::size_t patches) {
  std::vector<std::vector<std::uint32_t>> members(patches);
  for (std::uint32_t f = 0; f < labels.size(); ++f) members[labels[f]].push_back(f);
  return members;
}

// The partition (VSA or geodesic Voronoi), split into disks, similar neighbours merged.
void make_initial_layout(const IndexedMesh& mesh_mm, const FaceGraph& graph,
                         const PatchGenOptions& options, PatchGenResult& result) {
  SurfacePartitionOptions partition;
  partition.regions =
      options.patches > 0
          ? options.patches
          : std::max<std::size_t>(
                16,
                static_cast<std::size_t>(std::lround(mesh_mm.triangles.size() * 300.0 / 200000.0)));
  partition.iterations = options.iterations;
  SurfacePartition p = options.method == PatchLayoutMethod::kVsa
                           ? partition_vsa(mesh_mm, graph, partition)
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
}

// Simulates every patch; splits those that do not come off with low stretch and tries the halves,
// for at most `refinement_rounds` rounds (the seed needs every initial patch removable). Returns
// each patch's per-face stretch; sets result.removability and the split counts.
std::vector<std::vector<double>> refine_until_removable(const IndexedMesh& mesh_mm,
                                                        const FaceGraph& graph,
                                                        const ExtractionCast& cast,
                                                        const PatchGenOptions& options,
                                                        PatchGenResult& result) {
  std::vector<PatchRemovability> removability;
  std::vector<std::vector<double>> stretch;
  std::vector<char> fresh(result.patches, 1);
  for (int round = 0;; ++round) {
    const auto members = faces_of_patches(result.patch_of_face, result.patches);
    removability.resize(result.patches);
    stretch.resize(result.patches);
    fresh.resize(result.patches, 1);
    tbb::parallel_for(std::size_t{0}, result.patches, [&](std::size_t patch) {
      if (!fresh[patch]) return;
      const MoldPiece piece = make_mold_piece(mesh_mm, members[patch]);
      const ExtractionResult r = simulate_extraction(cast, piece.mesh, options.extraction);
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
      const std::int32_t added = split_patch_in_two_in_place(graph, result.patch_of_face,
                                                             static_cast<std::int32_t>(patch));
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
  result.removability = std::move(removability);
  return stretch;
}

// Per-face stretch, the worst patch and the count of patches that do not come off.
void summarise_removability(const std::vector<std::vector<double>>& stretch,
                            const PatchGenOptions& options, PatchGenResult& result) {
  const auto members = faces_of_patches(result.patch_of_face, result.patches);
  for (std::size_t patch = 0; patch < result.patches; ++patch) {
    const PatchRemovability& r = result.removability[patch];
    for (std::size_t i = 0; i < members[patch].size(); ++i)
      result.face_max_stretch[members[patch][i]] = stretch[patch][i];
    if (r.max_stretch > result.worst_stretch || result.worst_patch < 0) {
      result.worst_stretch = r.max_stretch;
      result.worst_patch = static_cast<std::int32_t>(patch);
    }
    if (r.status != ExtractionStatus::kExtracted || r.max_stretch > options.stretch_limit)
      ++result.not_removable;
  }
}

}  // namespace

PatchGenResult run_patchgen(const IndexedMesh& mesh_mm, const PatchGenOptions& options,
                            const ExtractionCast* cast) {
  if (mesh_mm.triangles.empty()) throw InvalidMesh("the mesh has no faces");
  const FaceGraph graph = build_face_graph(mesh_mm);
  require_closed(graph);
  PatchGenResult result;
  make_initial_layout(mesh_mm, graph, options, result);
  if (!options.check_removable) return result;

  std::unique_ptr<ExtractionCast> own;
  if (!cast) {
    own = std::make_unique<ExtractionCast>(mesh_mm);
    cast = own.get();
  }
  const auto stretch = refine_until_removable(mesh_mm, graph, *cast, options, result);
  result.boundaries = patch_boundaries(mesh_mm, graph, result.patch_of_face);
  summarise_removability(stretch, options, result);
  return result;
}

CutLayout patch_cut_layout(const IndexedMesh& mesh_mm, const PatchGenResult& result,
                           const PatchGenOptions& options) {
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
