#pragma once
// `flexmold check`: the properties the seed (section 3.1) requires of an input mesh, measured on
// a mesh already in millimetres. Defects (errors) make the mesh unusable; warnings do not.

#include <optional>
#include <string>
#include <vector>

#include "planner/mesh/indexed_mesh.h"

namespace flexcast {

/// Options of run_mesh_check; lengths in millimetres.
struct MeshCheckOptions {
  std::size_t face_budget = 300000;     ///< faces above this get a warning (seed 3.1)
  double min_dimension_mm = 50.0;       ///< castable range, lower end (seed: 5 cm)
  double max_dimension_mm = 180.0;      ///< castable range, upper end (seed: 18 cm)
  double needle_min_angle_deg = 1.0;    ///< triangles with a smaller angle are "needles" (warning)
  bool find_self_intersections = true;  ///< run the exact self-intersection test
  bool allow_components = false;        ///< a mold output: several pieces are not a defect
};

/// One connected component: its faces and signed volume (negative: inward, or a void).
struct MeshComponent {
  std::size_t faces = 0;  ///< triangles in it
  double volume_ml = 0;   ///< signed enclosed volume (meaningful when it is closed)
  BoundingBox bbox_mm;    ///< its bounding box
};

/// One defect or warning: a stable key, how many, one example, and a sentence for people.
struct CheckFinding {
  std::string key;        ///< e.g. "non_manifold_edges", "size_range"
  std::size_t count = 0;  ///< how many elements have it
  std::string example;    ///< one example, e.g. "face 17" or "edge (4, 9)"
  std::string message;    ///< full sentence: what, how many, example, what to do
};

/// Everything `flexmold check` reports.
struct MeshCheckResult {
  std::size_t vertices = 0;                   ///< vertex count
  std::size_t faces = 0;                      ///< triangle count
  std::size_t edges = 0;                      ///< distinct undirected edges
  std::size_t components = 0;                 ///< connected components (through shared vertices)
  std::vector<MeshComponent> component_list;  ///< every component, largest volume first
  std::optional<int> genus;                   ///< sum over components; unset if not a manifold
  std::size_t boundary_edges = 0;             ///< edges with one face (holes)
  std::size_t boundary_loops = 0;             ///< holes, counted as connected boundary curves
  std::size_t non_manifold_edges = 0;         ///< edges with three or more faces
  std::size_t non_manifold_vertices = 0;      ///< vertices whose faces form more than one fan
  bool manifold = false;                      ///< no non-manifold edge or vertex
  bool orientable = false;                    ///< faces can be oriented consistently
  std::size_t flipped_faces = 0;              ///< faces against the orientation of their component
  bool consistently_oriented = false;         ///< orientable and nothing flipped
  bool outward = false;                       ///< signed volume positive (normals point out)
  bool watertight = false;                    ///< no boundary edge
  std::size_t self_intersections = 0;         ///< intersecting face pairs
  std::size_t degenerate_faces = 0;           ///< repeated index or collinear corners
  std::size_t needle_faces = 0;               ///< smallest angle under the needle limit
  double volume_ml = 0;                       ///< enclosed volume by the divergence theorem
  double area_cm2 = 0;                        ///< surface area
  BoundingBox bbox_mm;                        ///< bounding box
  std::vector<std::pair<std::uint32_t, std::uint32_t>> intersecting_pairs;  ///< examples kept
  std::vector<CheckFinding> errors;    ///< defects: the mesh cannot be used as is
  std::vector<CheckFinding> warnings;  ///< worth knowing, not blocking
  /// True when there is no defect.
  bool valid() const { return errors.empty(); }
};

/// Checks a mesh whose coordinates are millimetres.
MeshCheckResult run_mesh_check(const IndexedMesh& mesh_mm, const MeshCheckOptions& options = {});

}  // namespace flexcast
