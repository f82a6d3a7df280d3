#pragma once
// Cut layouts and shapes for the mold, support and recipe tests, built in code (the Unfolder does
// not exist yet): a cut along mesh edges between two vertices, a layout with a fingerprint, and a
// "sea urchin" whose arms need air vents in every orientation.

#include <vector>

#include "planner/io/cut_layout.h"
#include "planner/mesh/indexed_mesh.h"
#include "planner/moldgen/mold_generator.h"

namespace flexcast::testing {

/// Shortest edge path (Dijkstra on edge lengths) from vertex `from` to vertex `to`.
std::vector<std::uint32_t> edge_path(const IndexedMesh& mesh, std::uint32_t from, std::uint32_t to);

/// Vertex with the largest coordinate `axis` (0 x, 1 y, 2 z); `lowest` for the smallest.
std::uint32_t extreme_vertex(const IndexedMesh& mesh, int axis, bool lowest);

/// Three edge paths from the north pole (largest z) to the south pole of a sphere of
/// `radius_mm` centred at the origin, through the equator vertices nearest 0, 120 and 240 degrees
/// of longitude: cut together, three lunes with a junction of three cuts at each pole.
std::vector<std::vector<std::uint32_t>> three_meridian_paths(const IndexedMesh& sphere,
                                                             double radius_mm);

/// An icosphere's poles and the frame its longitudes are measured in: `north` is vertex 0,
/// `south` its antipode, `axis` points at the north pole, longitude 0 is `b1`, 90 degrees `b2`.
struct PoleFrame {
  std::uint32_t north = 0, south = 0;  ///< the poles
  Eigen::Vector3d axis, b1, b2;        ///< unit vectors
};

/// The PoleFrame of an icosphere centred at the origin (centrally symmetric).
PoleFrame pole_frame(const IndexedMesh& sphere);

/// A smooth meridian of an icosphere of `radius_mm` from pole to pole at `longitude` (radians,
/// PoleFrame), as the Unfolder's smoothing writes a cut: points on the mesh every about `step_mm`
/// inside faces (kNoCutVertex) with the faces under them, the poles mesh vertices, its length.
/// Its id and patches are left for the caller.
Cut smooth_meridian_cut(const IndexedMesh& sphere, const PoleFrame& poles, double radius_mm,
                        double longitude, double step_mm);

/// Layout for `mesh_mm` (scale 1) with one cut per vertex path.
CutLayout make_layout(const IndexedMesh& mesh_mm,
                      const std::vector<std::vector<std::uint32_t>>& cut_paths);

/// Twelve box arms (length `arm_mm` from the centre, square side `width_mm`) along the
/// icosahedron's vertex directions, as overlapping closed boxes.
IndexedMesh make_sea_urchin(double arm_mm, double width_mm);

/// Generalised winding number of `p` for a closed mesh: about 1 inside, 0 outside.
double winding_number(const IndexedMesh& mesh, const Eigen::Vector3d& p);

/// Faces whose bounding box comes within `margin_mm` of the box of segment [a, b].
std::vector<std::uint32_t> faces_near_segment(const IndexedMesh& mesh, const Eigen::Vector3d& a,
                                              const Eigen::Vector3d& b, double margin_mm);

/// Inside a closed mesh: odd number of crossings of the ray p + s dir (s > 0) with `faces`.
bool inside_by_ray(const IndexedMesh& mesh, const std::vector<std::uint32_t>& faces,
                   const Eigen::Vector3d& p, const Eigen::Vector3d& dir);

/// Connected components of the faces (through shared vertices); component index per face.
std::vector<std::uint32_t> face_components(const IndexedMesh& mesh, std::size_t* count);

}  // namespace flexcast::testing

namespace flexcast::testing {

/// How much of a layout's cuts a printed mold really opens, measured on the mold mesh alone.
struct CutProbe {
  double length_mm = 0;      ///< probed cut length
  double open_mm = 0;        ///< of which open at a quarter, half and three quarters of the wall
  std::size_t stations = 0;  ///< probe stations (every 0.5 mm along every cut)
  std::size_t closed_stations = 0;           ///< stations with a probe inside the mold solid
  std::uint32_t first_closed_cut = 0;        ///< cut of the first closed station
  Eigen::Vector3d first_closed_mm{0, 0, 0};  ///< its position on the cut, mesh frame
  std::vector<Eigen::Vector3d> closed_mm;    ///< every closed station's position, mesh frame
  std::vector<int> closed_depth;             ///< its first closed depth (1, 2, 3 quarters)
  std::vector<std::uint32_t> closed_cut;     ///< its cut id
};

/// Probes every cut of `layout` on `mold_mm` (casting frame, `rotation` from the mesh frame):
/// from points on the cut, along the normal of the mesh edge they lie on, points a quarter, half
/// and three quarters of `wall_mm` deep must lie outside the mold solid (the side of the nearest
/// mold face they are on decides); points closer to the mesh than half their depth (beside a
/// concave corner, in the solid next to the slot) are skipped. Independent of MoldGen's code:
/// mold faces and mesh faces only.
CutProbe probe_cuts(const IndexedMesh& mold_mm, const Eigen::Matrix3d& rotation,
                    const IndexedMesh& mesh_mm, const CutLayout& layout, double wall_mm);

/// True when, from `point_mm` on the cavity surface (mesh frame), points a quarter, half and
/// three quarters of `wall_mm` out along `normal` all lie outside the mold solid.
bool open_through_wall(const IndexedMesh& mold_mm, const Eigen::Matrix3d& rotation,
                       const Eigen::Vector3d& point_mm, const Eigen::Vector3d& normal,
                       double wall_mm);

/// Largest distance from `samples` points spread over the faces of `from` (area-weighted, fixed
/// seed, every face's centroid and corners besides) to the surface of `to`, mm; points farther
/// than `reach_mm` from every face of `to` count as `reach_mm`.
double sampled_distance_mm(const IndexedMesh& from, const IndexedMesh& to, std::size_t samples,
                           double reach_mm);

/// Box from the origin to `size_mm`, every side a grid of `cells` rectangles (two triangles
/// each), outward.
IndexedMesh make_grid_box(const Eigen::Vector3d& size_mm, const Eigen::Vector3i& cells);

/// Cube of side `size_mm` from the origin, every face an n x n grid of squares (two triangles).
IndexedMesh make_grid_cube(double size_mm, int n);

/// Latitude-longitude sphere with `rings` (even) rings and `segments` per ring; the equator is
/// the ring of vertices at z = 0.
IndexedMesh make_uv_sphere(double radius_mm, int rings, int segments);

/// Layout whose pieces are the face regions the cuts separate (flood fill across uncut edges).
CutLayout make_layout_with_pieces(const IndexedMesh& mesh_mm,
                                  const std::vector<std::vector<std::uint32_t>>& cut_paths);

/// A 10 mm latitude-longitude sphere (24 rings, 48 segments) cut round its equator into two
/// pieces, MoldGen's options for it (200 vent directions, +x up, every voxel's triangles) and its
/// full-resolution mold: the reference the lean-mesh tests compare with, made once per program.
struct EquatorCutSphere {
  IndexedMesh mesh;     ///< the sphere, mm
  CutLayout layout;     ///< its two hemispheres
  MoldOptions options;  ///< as described above
  MoldResult full;      ///< run_moldgen with `options`
};

/// The EquatorCutSphere, built on the first call.
const EquatorCutSphere& equator_cut_sphere();

/// The EquatorCutSphere molded again with other options (a lean mesh), beside its full mold.
struct RemoldedSphere {
  const EquatorCutSphere& sphere;  ///< the full-resolution reference
  MoldOptions options;             ///< the options of `lean`
  MoldResult lean;                 ///< run_moldgen with `options`
};

/// Molds the EquatorCutSphere with `options`.
RemoldedSphere remold_equator_cut_sphere(const MoldOptions& options);

/// Stations on the EquatorCutSphere's cut (every fifth of its 48 segments, at the middle of the
/// segment, on the sphere's faces), mesh frame.
std::vector<Eigen::Vector3d> equator_cut_stations();

/// Open width across the EquatorCutSphere's cut at `q` (a station), `depth_mm` into the wall:
/// how far up and down from `q` the points stay outside the mold solid, at most 2 mm each way.
double equator_open_width_mm(const MoldResult& mold, const Eigen::Vector3d& q, double depth_mm);

}  // namespace flexcast::testing
