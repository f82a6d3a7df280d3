#pragma once
// Smooth cut curves (issue 17, section 3). PatchGen's borders, and so every cut, are staircases of
// the scan's edges. Every candidate cut of a layout becomes a smooth curve on the surface between
// its two ends (junctions, or a fixed point of a closed loop), by curve shortening constrained to
// the band of the two patches it separates:
//
//   staircase ─► resample at step h ─► Laplacian step of every inner point ─► closest point of the
//                      ▲                                                     band's faces
//                      └──────────── resample every few steps, `iterations` times ◄┘
//
// The band of a cut is the faces of its two patches within `band_rings` face rings of its
// staircase, each face given to the nearest cut (breadth first), so two curves never share a face
// away from the faces along their own edges and no curve ever lies on a third patch. The scan's
// mesh is kept: the consumers take the piece boundary from the curves (the verification's remesh
// moves its borders onto them, MoldGen cuts its slits along them).

#include <array>
#include <cstdint>
#include <vector>

#include "planner/extraction/labelled_remesh.h"
#include "planner/io/cut_layout.h"
#include "planner/mesh/indexed_mesh.h"
#include "planner/unfolder/cut_graph.h"

namespace flexcast {

/// Options of smooth_cut_curves.
struct CutSmoothingOptions {
  double step_mm = 0;      ///< arc step of the curves, mm (0: half the mesh's mean edge length)
  int iterations = 150;    ///< Laplacian steps
  int resample_every = 5;  ///< steps between resamplings at `step_mm`
  double weight = 0.5;     ///< fraction of the Laplacian moved per step (0 < w <= 1)
  int band_rings = 5;      ///< face rings around the staircase the curve may move in
};

/// One smooth curve: points on the surface from the staircase's first vertex to its last.
struct SmoothCurve {
  std::array<std::int32_t, 2> patches{-1, -1};  ///< the patches it separates
  std::vector<Eigen::Vector3d> points_mm;       ///< points on the surface, mm
  std::vector<std::uint32_t> face;              ///< the band face every point lies on
  std::array<std::uint32_t, 2> end_vertices{};  ///< mesh vertices of the two ends
  std::array<std::uint32_t, 2> side_faces{};  ///< faces left and right of the first staircase edge
  std::vector<std::uint32_t> band;            ///< faces the curve may lie on
  double length_mm = 0;                       ///< polyline length
};

/// The curves of every candidate cut.
struct CutSmoothing {
  std::vector<SmoothCurve> curves;  ///< one per CutGraph polyline, same order
  double step_mm = 0;               ///< arc step used, mm
};

/// Smooths every polyline of `graph` (a CutGraph of `mesh_mm` and `patch_of_face`) into a curve
/// on the surface inside its band. UsageError on options out of range.
CutSmoothing smooth_cut_curves(const IndexedMesh& mesh_mm,
                               const std::vector<std::int32_t>& patch_of_face,
                               const CutGraph& graph, const CutSmoothingOptions& options = {});

/// Replaces the cuts of `layout` (on `mesh_mm`), made from `kept_polylines` in that order, with
/// their smooth curves: points (kNoCutVertex between the ends) and the faces under them, lengths,
/// total length and tortuosity; the staircases stay in Cut::staircase_vertices and
/// CutLayout::staircase_tortuosity. The pieces follow the curves: the faces no curve runs over
/// fall into the regions the curves separate, each region takes the piece its faces vote for (a
/// face no curve moved past its own, a face beside a curve the piece of its side), and a face a
/// curve runs over the piece of its side (or of its neighbours), so that across every edge between
/// two pieces a curve runs, as across a staircase, junctions included.
void use_smooth_cuts(const IndexedMesh& mesh_mm, const CutSmoothing& smoothing,
                     const std::vector<std::uint32_t>& kept_polylines, CutLayout& layout);

/// Where a remesh's border vertex between two labels goes: the closest point of the curves
/// between those patches (labelled_remesh.h), or the point itself when they have none.
BorderProjection border_projection(const CutSmoothing& smoothing);

}  // namespace flexcast
