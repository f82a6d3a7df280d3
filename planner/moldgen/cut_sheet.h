#pragma once
// Cut sheets: the surface along which a cut slices the mold wall, and the V-shaped slot around it.
//
// A sheet is ruled: from every point q of the cut polyline a straight ruling leaves the object
// along one direction d (at a vertex the mesh's angle-weighted vertex normal, at the middle of an
// edge the edge's normal, blended between) until it is out of the wall;
// where the cut passes under a socket, the ruling then rises along the casting "up" through the
// socket (and, outside the wall only, drops to the socket's foot), so the slot also splits the
// socket. Neighbouring rulings are joined by thin quads (two
// triangles each, every half millimetre), so the sheet is one continuous surface along the whole
// polyline, through sharp turns, and through junctions (cuts that meet at a vertex share its
// ruling at the vertex). The slot is everything closer to the sheet than the half-width of the V at
// that height: half the cut gap at the inner surface, widening outward.
//
// A sheet starts inside the object, where the voxels resolve it: the TPU is wherever the sampled
// distance is between 0 and the wall, and at a knife edge (two faces at a small angle) the
// sampled object begins up to a millimetre below the cut line (half its thickness is under a
// voxel there), so the TPU wraps round the unresolved tip. Every ruling is therefore continued
// back into the object until the sampled distance is a voxel inside (or the object thins again,
// or a wall thickness): the sheet cuts through the whole wall wherever the TPU is.
//
// Where two sheets meet at an angle (a sharp turn of one cut, or a junction of several), the
// solid between them ends in a wedge that is thinner than a voxel near its tip; sampled, the tip
// falls apart into loose specks. The wedge is therefore cut back to where it is two voxels
// thick (a sector fill at every vertex whose sheets meet at less than 135 degrees), but never
// past half the shorter of its two legs: a cut along mesh edges is a staircase that turns again
// a face or two further on, and fills reaching that far met the fill of the next turn across the
// strip of TPU between them and cut a bit of the piece loose (issue 23, the fish's speck at a
// 22-degree hairpin followed by an 83-degree turn). A leg is the cut's straight run from the
// vertex, up to where it turns by 45 degrees or more: on a staircase an edge or two, on a smooth
// curve (points a fraction of a millimetre apart) its whole run; measured as the first segment,
// the fills of smooth cuts stopped a few tenths of a millimetre from their junctions and the
// wedges' tips fell apart into specks (mushroom at 60 mm).
//
// Where the object faces itself across a gap narrower than two walls (a groove, the space between
// an ear and the head), the TPU of the two sides is one solid; when the two sides belong to
// different pieces, no sheet along a cut splits it. The slot therefore also runs along the
// medial surface between the pieces there: a wall point whose nearest face of its own piece and
// nearest face of another piece lie on opposite sides of it (more than 90 degrees apart, seen
// from the point) is in the slot when it is closer to the middle than the V's half-width. A ruling
// ends where the wall of one of the two pieces its cut separates no longer reaches: beyond, the
// TPU is one piece's (or belongs to a far side the split keeps apart), and a sheet through it cut
// a wedge of it loose between the sheet, the split and the outer surface (smooth cuts on spot
// whose rulings leaned over a trough of one piece: fragments of 6.6 and 0.4 mm3).
//
// Why not measure the slot on the object's surface (the foot point of p against the polyline)?
// Above a concave crease (where patch boundaries like to run) the foot of a wall point lies on
// either face, up to a wall height away from the crease: the slot closed a fraction of a
// millimetre above the inner surface along every concave crease. A sheet has no such blind spot.

#include <Eigen/Core>
#include <array>
#include <vector>

#include "planner/io/cut_layout.h"
#include "planner/mesh/indexed_mesh.h"
#include "planner/moldgen/distance_field.h"
#include "planner/moldgen/mold_geometry.h"

namespace flexcast {

/// Options of the cut sheets; lengths in millimetres.
struct CutSheetOptions {
  double gap_mm = 0.3;          ///< slot width at the inner surface
  double angle_deg = 30.0;      ///< full opening angle of the V profile
  double wall_mm = 2.5;         ///< shell thickness
  double voxel_mm = 0.1;        ///< voxel of the field the slot is carved into (margins, steps)
  double max_ruling_walls = 6;  ///< a ruling gives up after this many wall thicknesses
};

/// A seat above the shell (funnel or straw socket) that cuts passing under it must also split.
struct SheetSocket {
  Eigen::Vector3d base_mm;  ///< axis point on the cavity surface
  double radius_mm = 0;     ///< outer radius of the socket
  double height_mm = 0;     ///< socket top above the base, along up
  double depth_mm = 0;      ///< socket foot below the base, along up
};

/// A point on a sheet where the slot must be open (used by MoldGen's own check).
struct SheetProbe {
  std::uint32_t cut = 0;      ///< cut id
  double along_mm = 0;        ///< arc length from the cut's first point
  double depth_fraction = 0;  ///< position along the ruling, 0 at the inner surface
  Eigen::Vector3d point_mm;   ///< the point, mesh frame
};

/// The ruled sheets of every cut of a layout, and the slot value around them.
class CutSheets {
 public:
  /// Builds the sheets of `layout` on `mesh_mm`, marching rulings through `field`; `up` is the
  /// casting direction (unit), `sockets` the seats the sheets must pass through.
  CutSheets(const IndexedMesh& mesh_mm, const CutLayout& layout, const DistanceField& field,
            const Eigen::Vector3d& up, const std::vector<SheetSocket>& sockets,
            const CutSheetOptions& options);

  /// Positive inside a slot: the V's half-width at the nearest sheet point minus the distance to
  /// that point, mm; -1e9 far from every sheet. `phi_mm` is the object's signed distance at p.
  double slot_value(const Eigen::Vector3d& p_mm, double phi_mm) const;
  /// Positive near the medial surface between two pieces that face each other across a gap (the
  /// V's widest half-width minus the distance to it, mm), at any height; -1e9 elsewhere. Pegs
  /// keep clear of it as of the sheets.
  double piece_split_value(const Eigen::Vector3d& p_mm) const { return split_value(p_mm, -1); }
  /// Points on the sheets, at every ruling (half a millimetre apart at most along each cut), at
  /// four depths of the wall and half-way up a socket where the ruling rises through one.
  std::vector<SheetProbe> probes() const;
  /// Cuts whose rulings ran out of length inside the wall (the slot cannot reach the outside).
  const std::vector<std::uint32_t>& stuck_cuts() const { return stuck_cuts_; }
  /// Widest half-width of any slot, mm.
  double max_half_width_mm() const { return max_half_width_; }
  /// Number of sheet triangles.
  std::size_t triangles() const { return triangles_.size(); }
  /// Number of sector fills (sharp turns and junctions).
  std::size_t sectors() const { return sectors_.size(); }

 private:
  struct Ruling {
    Eigen::Vector3d q, d;
    double length = 0;         // along d, through the wall
    double depth = 0;          // back along -d, into the object as the voxels resolve it
    double rise = 0;           // then along up, through a socket
    double drop = 0;           // and down from the knee to the socket's foot, outside the wall
    std::int64_t vertex = -1;  // index in the cut polyline, -1 between its points
  };
  struct SheetTriangle {
    std::array<Eigen::Vector3d, 3> corner;
    Eigen::Vector3d height;     // distance along the ruling at each corner
    bool outside_wall = false;  // carves only outside the shell (the socket below the knee)
  };
  struct Sector {
    Eigen::Vector3d q, d, n1, n2;  // apex, ruling, inward normals of the two sides
    double inv_two_sin = 0, radius_cap = 0, length = 0, depth = 0;
  };
  Ruling make_ruling(const Eigen::Vector3d& q, const Eigen::Vector3d& normal,
                     const DistanceField& field) const;
  double inward_depth(const Eigen::Vector3d& q, const Eigen::Vector3d& d,
                      const DistanceField& field) const;
  void add_rise(std::vector<Ruling>& rulings) const;
  void add_quad(const Ruling& r0, const Ruling& r1);
  void add_sectors(const CutLayout& layout);
  double sector_value(const Sector& s, const Eigen::Vector3d& p) const;
  void add_piece_faces(const IndexedMesh& mesh_mm, const CutLayout& layout);
  double split_value(const Eigen::Vector3d& p, double phi) const;
  std::array<std::pair<std::int32_t, double>, 2> nearest_pieces(const Eigen::Vector3d& p) const;
  double piece_distance(const Eigen::Vector3d& p, std::int32_t piece) const;
  double half_width(double height_mm) const;

  CutSheetOptions options_;
  Eigen::Vector3d up_;
  std::vector<SheetSocket> sockets_;
  double tan_half_ = 0, max_half_width_ = 0;
  std::vector<std::uint32_t> cut_ids_;
  std::vector<std::vector<Ruling>> rulings_;  // per cut, per polyline point
  std::vector<SheetTriangle> triangles_;
  std::vector<Sector> sectors_;
  std::vector<std::uint32_t> stuck_cuts_;
  mold_detail::PrimitiveGrid grid_, sector_grid_, face_grid_;
  std::vector<std::array<Eigen::Vector3d, 3>> faces_;  // the object's faces, for the medial split
  std::vector<std::int32_t> face_piece_;
};

/// Angle-weighted unit normal of every vertex of a closed outward mesh.
std::vector<Eigen::Vector3d> angle_weighted_normals(const IndexedMesh& mesh);

}  // namespace flexcast
