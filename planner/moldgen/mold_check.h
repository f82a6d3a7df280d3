#pragma once
// MoldGen's own check of the mold it is about to write (issue 23): every cut open through the
// wall along its whole length, and the mold coming apart into exactly the layout's pieces.
//
//   cut openings: the contoured field, sampled on the cut sheets at four depths of the wall
//                 every probe spacing along each cut, must be outside the solid everywhere;
//   pieces:       every connected component of the mold mesh is attributed to the layout
//                 pieces whose faces its inner (cavity) surface lies on; one component per
//                 piece, none without a piece, and its TPU volume near the piece's expected
//                 volume (see expected_piece_volumes_ml).

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "planner/io/cut_layout.h"
#include "planner/mesh/indexed_mesh.h"
#include "planner/moldgen/cut_sheet.h"
#include "planner/moldgen/distance_field.h"

namespace flexcast {

/// How open one cut came out.
struct CutOpening {
  std::uint32_t cut = 0;                   ///< cut id
  double length_mm = 0;                    ///< polyline length
  double open_length_mm = 0;               ///< length where the slot is open at every probed depth
  bool closed_somewhere = false;           ///< some probe was inside the solid
  double first_closed_along_mm = 0;        ///< arc length of the first closed probe
  double first_closed_depth_fraction = 0;  ///< its depth, 0 inner surface, 1 outside
  Eigen::Vector3d first_closed_point_mm{0, 0, 0};  ///< its position, mesh frame
  std::size_t pegs = 0;                            ///< pegs placed along it (both sides)
};

/// Open length of every cut from the contoured field's values at the sheet probes.
std::vector<CutOpening> measure_cut_openings(const CutLayout& layout,
                                             const std::vector<SheetProbe>& probes,
                                             const std::vector<double>& values);

/// One connected piece of the printed mold.
struct MoldComponent {
  double volume_ml = 0;                 ///< TPU volume
  std::int32_t piece = -1;              ///< layout piece its cavity surface lies on (-1: none)
  std::size_t inner_samples = 0;        ///< cavity-surface vertices that voted
  std::size_t other_piece_samples = 0;  ///< of those, on faces of other pieces
  std::int32_t other_piece = -1;        ///< the most frequent other piece
  Eigen::Vector3d other_piece_point_mm{0, 0, 0};  ///< a sample on that other piece, mesh frame
  /// Where the component joins pieces across a cut: mold edges whose two ends lie on the cavity
  /// surface of different pieces, grouped into places 2 mm across (the first edge's midpoint of
  /// each, mesh frame), with the number of edges at each place.
  std::vector<Eigen::Vector3d> junctions_mm;
  std::vector<std::size_t> junction_edges;  ///< edges at each place
  Eigen::Vector3d centroid_mm{0, 0, 0};     ///< vertex centroid, mesh frame
};

/// Connected components of `mold_mm` (mesh frame), each with its volume and the layout piece
/// its cavity surface lies on (through `field`'s zero level and the nearest face of `mesh_mm`).
std::vector<MoldComponent> attribute_components(const IndexedMesh& mold_mm,
                                                const IndexedMesh& mesh_mm, const CutLayout& layout,
                                                const DistanceField& field);

/// Where on the layout's cuts a point lies closest: the cut id, the arc length along it and the
/// distance, mm (cut -1 when the layout has no cut).
struct CutPlace {
  std::int64_t cut = -1;   ///< cut id
  double along_mm = 0;     ///< arc length from the cut's first point
  double distance_mm = 0;  ///< from the point to the cut polyline
};

/// The cut closest to `point_mm` (mesh frame).
CutPlace nearest_cut_place(const CutLayout& layout, const Eigen::Vector3d& point_mm);

/// Material added to the shell at a point (a peg, a share of a socket), mm³.
struct AttachedVolume {
  Eigen::Vector3d point_mm;  ///< where it stands, near the cavity surface, mesh frame
  double volume_mm3 = 0;     ///< how much TPU it adds
};

/// What the slots carve out of the wall at `p_mm` whose object distance is `phi_mm`: positive
/// inside a slot (mm, distance-like), negative elsewhere.
using CarvedField = std::function<double(const Eigen::Vector3d& p_mm, double phi_mm)>;

/// Expected TPU volume of every layout piece, ml: the piece's own share of the wall (the points
/// between the cavity surface and `wall_mm` out whose nearest object face is on the piece,
/// sampled every two voxels of `field`), less what `carved` removes from it (the slots, their
/// sector fills and the medial split), plus what is attached on its faces. Unlike area × wall
/// (or the Steiner formula), it counts the wall once where the walls of a concave region or of
/// two sides of a groove overlap, and takes off the slots as carved.
std::vector<double> expected_piece_volumes_ml(const IndexedMesh& mesh_mm, const CutLayout& layout,
                                              const DistanceField& field, double wall_mm,
                                              const CarvedField& carved,
                                              const std::vector<AttachedVolume>& attached);

/// Piece of every face (layout.piece_of_face, or all 0 when the layout has none).
std::vector<std::int32_t> piece_of_faces(const IndexedMesh& mesh_mm, const CutLayout& layout);

}  // namespace flexcast
