#pragma once
// `flexmold repair`: makes a mesh castable (what `flexmold check` requires) and says what it
// changed. Local fixes first, which move no vertex: weld exact duplicates, drop repeated and
// duplicate faces, split non-manifold vertices and edges, drop loose debris, orient every piece
// consistently and outward, close holes (each reported with its size), collapse or flip needle
// triangles. When that is not enough (self-intersections, pieces to unite, sheets on an edge)
// the surface is rebuilt from its signed distance field, snapped back onto the valid input and
// decimated towards the input's face count; the deviation from the valid input is measured.
//
//   check ─► valid? ─► unchanged
//     └─► local fixes ─► check ─► valid? ─► needles ─► check ─► measure deviation
//                          └─► rebuild (level set) ─► needles ─► check ─► measure deviation

#include <string>
#include <vector>

#include "planner/check/mesh_check.h"
#include "planner/mesh/indexed_mesh.h"
#include "planner/repair/deviation.h"
#include "planner/repair/hole_filling.h"

namespace flexcast {

/// Options of repair_mesh; lengths in millimetres.
struct RepairOptions {
  double max_deviation_mm =
      0.05;             ///< the result stays this close to the valid input (goal, measured)
  double voxel_mm = 0;  ///< level-set voxel of a rebuild; 0: from the bound and the size
  bool keep_components =
      false;  ///< keep every piece (united where they touch) instead of dropping debris
  double debris_volume_fraction =
      0.01;  ///< pieces under this fraction of the largest piece's volume are debris
  double max_hole_area_fraction =
      0.3;  ///< a hole needing a patch larger than this fraction of the area is refused
  std::size_t face_budget = 0;  ///< faces of a rebuilt result; 0: the input's face count
  std::size_t max_voxels =
      60000000;                ///< the voxel grows until the band's estimated voxels fit this
  bool force_rebuild = false;  ///< rebuild even when local fixes would do
};

/// One change repair made: a stable key, how many, and a sentence for people.
struct RepairChange {
  std::string key;        ///< e.g. "holes_closed", "rebuilt"
  std::size_t count = 0;  ///< how many elements it touched
  std::string message;    ///< full sentence
};

/// Everything repair_mesh found, did and measured.
struct RepairResult {
  IndexedMesh mesh;                       ///< the repaired mesh, mm (the input when unchanged)
  MeshCheckResult before;                 ///< check of the input
  MeshCheckResult after;                  ///< check of the result
  bool repaired = false;                  ///< the result passes the check
  bool changed = false;                   ///< false: the input was valid and is returned as it is
  std::string failure;                    ///< why it cannot be repaired (empty when repaired)
  std::vector<RepairChange> changes;      ///< what was changed, in order
  std::vector<repair::HoleReport> holes;  ///< every hole found, with its size
  bool rebuilt = false;                   ///< the surface was rebuilt from a level set
  double voxel_mm = 0;                    ///< level-set voxel used (rebuilt only)
  repair::Deviation deviation;            ///< distance of the result from the valid input
  bool deviation_within_bound = true;     ///< deviation.max_mm <= max_deviation_mm
  std::size_t faces_cut = 0;      ///< faces cut out around self-intersections (cut and patch)
  double patch_deviation_mm = 0;  ///< farthest point of those patches from the input surface
};

/// Repairs a mesh in millimetres; never throws for a defect, says in `failure` what stops it.
RepairResult repair_mesh(const IndexedMesh& mesh_mm, const RepairOptions& options = {});

}  // namespace flexcast
