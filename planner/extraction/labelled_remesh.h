#pragma once
// Isotropic remeshing of a surface whose faces carry labels (patch ids): a second discretisation
// of a cut layout, independent of the decimated copy the Unfolder optimised on (issue 17). As in
// Botsch & Kobbelt 2004 (PMP's uniform remeshing), a few rounds of
//
//   split edges > 4/3 L ─► collapse edges < 4/5 L ─► flip towards valence 6 ─► relax tangentially
//        ▲                                                                      and project back
//        └──────────────────────────── `iterations` times ◄──────────────────────────┘
//
// with the label borders as features: a border edge is split or collapsed only along itself,
// border vertices never move off the border (they are not relaxed), junctions of three or more
// labels never move (other border vertices may be moved onto given curves, see below), and no
// operation changes the set of labels around a vertex, so every label region keeps its topology and
// every border between two labels keeps its two junctions.

#include <cstdint>
#include <functional>
#include <vector>

#include "planner/mesh/indexed_mesh.h"

namespace flexcast {

/// Options of remesh_keeping_labels.
struct LabelledRemeshOptions {
  double target_edge_mm = 2.0;        ///< wanted edge length L, mm
  int iterations = 5;                 ///< rounds of split, collapse, flip and relaxation
  double max_normal_turn_deg = 40.0;  ///< a collapse or flip may turn no face normal further
};

/// The remeshed surface.
struct LabelledRemesh {
  IndexedMesh mesh;                         ///< remeshed surface, same units as the input
  std::vector<std::int32_t> labels;         ///< label of every face
  std::vector<std::int64_t> source_vertex;  ///< input vertex of every vertex kept from the input
                                            ///< (every junction is), -1 for a new one
};

/// Moves a point onto the surface being remeshed (its closest point).
using SurfaceProjection = std::function<Eigen::Vector3d(const Eigen::Vector3d&)>;

/// Moves a point on the border between labels `a` < `b` onto the curve that border should follow.
using BorderProjection =
    std::function<Eigen::Vector3d(std::int32_t a, std::int32_t b, const Eigen::Vector3d&)>;

/// Remeshes the closed manifold `mesh` to edges of about `options.target_edge_mm`, keeping its
/// face labels' regions and borders; relaxed and new vertices are put back on the surface with
/// `project`. With `border`, every vertex on a border between two labels is moved onto its curve
/// before each relaxation (the whole way where no face turns past `max_normal_turn_deg`, else half
/// way), so the borders follow smooth cut curves instead of the input's edges. InvalidMesh if
/// `labels` does not match the faces or the mesh is not manifold.
LabelledRemesh remesh_keeping_labels(const IndexedMesh& mesh,
                                     const std::vector<std::int32_t>& labels,
                                     const SurfaceProjection& project,
                                     const LabelledRemeshOptions& options = {},
                                     const BorderProjection& border = {});

}  // namespace flexcast
