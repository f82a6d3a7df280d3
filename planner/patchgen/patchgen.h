#pragma once
// PatchGen, the seed's first stage (section 2.2.3): partition the surface into small disk-like
// patches whose borders are the candidate cuts, merge near-flat neighbours, and check that every
// patch comes off the cast on its own with low stretch.
//
//   partition (VSA or geodesic Voronoi + Lloyd) ─► split non-disks ─► merge normals < π/16
//        ─► (split again if needed) ─► extraction simulation of every patch
//        ─► split the ones that do not come off, simulate the halves (a few rounds) ─► boundaries
//        χ_ij

#include <cstdint>
#include <numbers>
#include <vector>

#include "planner/extraction/extraction_cast.h"
#include "planner/extraction/extraction_simulation.h"
#include "planner/io/cut_layout.h"
#include "planner/mesh/indexed_mesh.h"
#include "planner/patchgen/patch_boundaries.h"

namespace flexcast {

/// Which initial partition to run.
enum class PatchLayoutMethod { kVsa, kVoronoi };

/// Options of PatchGen.
struct PatchGenOptions {
  PatchLayoutMethod method = PatchLayoutMethod::kVsa;  ///< initial partition
  std::size_t patches = 0;  ///< seeds of the partition; 0: 300 per 200K faces, at least 16
  int iterations = 12;      ///< VSA rounds or Lloyd rounds
  double merge_angle_rad = std::numbers::pi / 16;  ///< merge neighbours whose normals differ less
  bool check_removable = true;                     ///< simulate the extraction of every patch
  double stretch_limit = 1.2;          ///< a patch is "low deformation" below this stretch
  int refinement_rounds = 6;           ///< rounds of splitting patches that are not removable
  std::size_t min_split_faces = 8;     ///< patches smaller than this are never split
  ExtractionOptions extraction = [] {  ///< simulation options for the removability check
    ExtractionOptions o;
    o.max_steps = 400;
    return o;
  }();
};

/// Removability of one patch.
struct PatchRemovability {
  ExtractionStatus status = ExtractionStatus::kInfeasible;  ///< how its extraction ended
  double max_stretch = 1;                                   ///< its maximum principal stretch
  int steps = 0;                                            ///< simulation steps
};

/// The patch layout and its report.
struct PatchGenResult {
  std::vector<std::int32_t> patch_of_face;      ///< patch of every face, 0..patches-1
  std::size_t patches = 0;                      ///< number of patches
  std::size_t initial_regions = 0;              ///< regions of the partition before clean-up
  std::size_t splits = 0;                       ///< non-disk patches split
  std::size_t merges = 0;                       ///< merges of near-flat neighbours
  std::size_t refinement_splits = 0;            ///< splits of patches that were not removable
  std::vector<PatchBoundary> boundaries;        ///< candidate cuts χ_ij
  std::vector<PatchRemovability> removability;  ///< per patch (empty if not checked)
  double worst_stretch = 1;                     ///< largest patch stretch
  std::int32_t worst_patch = -1;                ///< the patch with it
  std::size_t not_removable = 0;                ///< patches not extracted or above the limit
  std::vector<double> face_max_stretch;         ///< per face, from its patch's simulation
};

/// Runs PatchGen on a closed manifold mesh in millimetres. `cast` (built from the same mesh) is
/// reused when given, else built here. InvalidMesh if an edge has more than two faces.
PatchGenResult run_patchgen(const IndexedMesh& mesh_mm, const PatchGenOptions& options = {},
                            const ExtractionCast* cast = nullptr);

/// The layout as `cut_layout.json` content: every boundary a cut, the patches as pieces.
CutLayout patch_cut_layout(const IndexedMesh& mesh_mm, const PatchGenResult& result,
                           const PatchGenOptions& options);

}  // namespace flexcast
