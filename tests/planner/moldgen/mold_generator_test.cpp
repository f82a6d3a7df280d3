#include "planner/moldgen/mold_generator.h"

#include <gtest/gtest.h>

#include <cmath>

#include "planner/check/mesh_check.h"
#include "planner/errors.h"
#include "planner/moldgen/distance_field.h"
#include "tests/planner/helpers/test_meshes.h"
#include "tests/planner/moldgen/mold_expectations.h"
#include "tests/planner/moldgen/mold_test_support.h"

namespace flexcast {
namespace {

using testing::make_icosphere;

constexpr double kRadius = 12.0;

// A sphere with one meridian cut from the north to the south pole, along mesh edges.
struct SphereCase {
  IndexedMesh mesh = make_icosphere(kRadius, 3);
  CutLayout layout;
  MoldOptions options;
  MoldResult result;
  SphereCase() {
    const auto path = testing::edge_path(mesh, testing::extreme_vertex(mesh, 2, false),
                                         testing::extreme_vertex(mesh, 2, true));
    layout = testing::make_layout(mesh, {path});
    options.vents.directions = 1000;
    result = run_moldgen(mesh, layout, options);
  }
};

const SphereCase& sphere_case() {
  static const SphereCase c;
  return c;
}

Eigen::Vector3d to_mesh_frame(const MoldResult& r, const Eigen::Vector3d& p) {
  return r.rotation.transpose() * p;
}

TEST(MoldGenerator, MoldIsClosedManifoldOrientedAndFreeOfSelfIntersections) {
  const MoldResult& r = sphere_case().result;
  EXPECT_NEAR(r.voxel_mm, 0.3 / 1.8, 1e-12) << r.voxel_reason;
  const MeshCheckResult check = testing::expect_sound_mold_mesh(r.mold_mm);
  EXPECT_EQ(check.components, 1u) << "cut, holes and pegs belong to one shell";
  EXPECT_GT(r.pegs, 0u);
}

TEST(MoldGenerator, ConvexObjectGetsOnlyThePourHole) {
  const MoldResult& r = sphere_case().result;
  ASSERT_EQ(r.openings.size(), 1u);
  EXPECT_TRUE(r.openings[0].pour);
  EXPECT_EQ(r.maxima, 1u);
  // The pour hole is at the top of the cavity in the casting frame (to the analysis resolution).
  EXPECT_GT(r.openings[0].cavity_point_mm.z(), kRadius - 0.1);
  EXPECT_LT((r.openings[0].cavity_point_mm - Eigen::Vector3d(0, 0, kRadius)).norm(),
            1.5 * r.analysis_voxel_mm);
}

TEST(MoldGenerator, WallIsAtLeastNinetyPercentOfTheThicknessAwayFromCutsAndHoles) {
  const SphereCase& c = sphere_case();
  const double t = c.options.shell_thickness_mm;
  const DistanceField object(c.mesh, 0.2, t + 2, 1);
  const double cut_reach =
      0.5 * c.options.cut_gap_mm + t * std::tan(M_PI / 12) + 2 * c.result.voxel_mm;
  std::size_t outer = 0, inner = 0;
  for (const Eigen::Vector3d& p_mold : c.result.mold_mm.positions) {
    const Eigen::Vector3d p = to_mesh_frame(c.result, p_mold);
    double to_cut = 1e9;
    for (const Eigen::Vector3d& q : c.layout.cuts[0].points_mm)
      to_cut = std::min(to_cut, (p - q).norm());
    if (to_cut < cut_reach + c.options.peg_offset_mm + c.options.peg_head_radius_mm + 1.0) continue;
    const Eigen::Vector3d o = to_mesh_frame(c.result, c.result.openings[0].cavity_point_mm);
    const Eigen::Vector3d up = c.result.up_mesh_frame;
    const Eigen::Vector3d radial = (p - o) - (p - o).dot(up) * up;
    if (radial.norm() < 0.5 * c.result.openings[0].socket_outer_diameter_mm + 1.0) continue;
    const double phi = object.signed_distance_mm(p);
    if (std::abs(phi) < 0.1 * t) {
      ++inner;
    } else {
      ++outer;
      EXPECT_GE(phi, 0.9 * t) << "thin wall at " << p.transpose();
    }
  }
  EXPECT_GT(inner, 1000u);
  EXPECT_GT(outer, 1000u);
}

TEST(MoldGenerator, CutLeavesTheRequestedGapAtTheInnerSurfaceAndWidensOutward) {
  const SphereCase& c = sphere_case();
  const Cut& cut = c.layout.cuts[0];
  const double gap = c.options.cut_gap_mm;
  int stations = 0;
  // Measured across the middle of cut segments (the edge path zig-zags; at its corners the
  // union of two prisms is wider than either). Inside the solid = odd ray crossings outward.
  const IndexedMesh& mold = c.result.mold_mm;
  for (std::size_t i = cut.points_mm.size() / 5; i < cut.points_mm.size() * 4 / 5; i += 3) {
    const Eigen::Vector3d q = 0.5 * (cut.points_mm[i] + cut.points_mm[i + 1]);
    const Eigen::Vector3d tangent = (cut.points_mm[i + 1] - cut.points_mm[i]).normalized();
    const Eigen::Vector3d normal = q.normalized();
    const Eigen::Vector3d side = normal.cross(tangent).normalized();
    const Eigen::Vector3d ray = c.result.rotation * (normal + 0.013 * tangent).normalized();
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
    for (double x : {-3.0, 3.0})
      for (double up : {0.0, 25.0}) {
        const Eigen::Vector3d corner = c.result.rotation * (q + x * side + up * normal);
        lo = lo.cwiseMin(corner);
        hi = hi.cwiseMax(corner);
      }
    const std::vector<std::uint32_t> faces = testing::faces_near_segment(mold, lo, hi, 0.5);
    auto open_width = [&](double depth) {
      // Widest interval around the cut line that is outside the mold solid.
      double left = 0, right = 0;
      for (double x = 0; x < 3; x += 0.01) {
        if (testing::inside_by_ray(mold, faces, c.result.rotation * (q + depth * normal + x * side),
                                   ray))
          break;
        right = x;
      }
      for (double x = 0; x < 3; x += 0.01) {
        if (testing::inside_by_ray(mold, faces, c.result.rotation * (q + depth * normal - x * side),
                                   ray))
          break;
        left = x;
      }
      return left + right;
    };
    // Never closed at the inner surface; elsewhere the V profile gap + 2 h tan(angle / 2), to
    // a voxel (the contour rounds the sharp inner corners by about half a voxel each side).
    EXPECT_GE(open_width(0.05), gap - 0.06) << "station " << i;
    const double tan_half = std::tan(0.5 * c.options.cut_angle_deg * M_PI / 180);
    EXPECT_GE(open_width(2.2),
              gap + 2 * 2.2 * std::tan(0.5 * c.options.cut_angle_deg * M_PI / 180) - 0.25)
        << "station " << i << ", near the outer surface";
    for (double depth : {0.4, 0.8, 1.6}) {
      const double expected = gap + 2 * depth * tan_half;
      EXPECT_NEAR(open_width(depth), expected, c.result.voxel_mm)
          << "station " << i << " depth " << depth << " at " << q.transpose();
    }
    ++stations;
  }
  EXPECT_GE(stations, 3);
}

TEST(MoldGenerator, CavityVolumeEqualsMeshVolumeWithinHalfAPercent) {
  const SphereCase& c = sphere_case();
  EXPECT_NEAR(c.result.cavity_volume_ml, c.result.mesh_volume_ml, 0.005 * c.result.mesh_volume_ml);
  // The printed cavity: mesh the closed shell and measure its inner wall.
  MoldOptions closed = c.options;
  closed.openings = false;
  closed.check = false;  // a closed shell: outer wall and cavity wall are two surfaces
  closed.vents.directions = 50;
  const MoldResult shell = run_moldgen(c.mesh, c.layout, closed);
  std::size_t count = 0;
  const auto component = testing::face_components(shell.mold_mm, &count);
  ASSERT_EQ(count, 2u) << "outer wall and cavity wall";
  std::vector<double> six_volume(2, 0);
  for (std::size_t f = 0; f < shell.mold_mm.triangles.size(); ++f) {
    const Triangle& t = shell.mold_mm.triangles[f];
    six_volume[component[f]] += shell.mold_mm.positions[t[0]].dot(
        shell.mold_mm.positions[t[1]].cross(shell.mold_mm.positions[t[2]]));
  }
  const double cavity_ml = -std::min(six_volume[0], six_volume[1]) / 6000.0;
  EXPECT_NEAR(cavity_ml, c.result.mesh_volume_ml, 0.005 * c.result.mesh_volume_ml);
  EXPECT_GT(c.result.cast_volume_ml, c.result.cavity_volume_ml);
}

TEST(MoldGenerator, EveryAirTrapIsReachedByAVentOrThePourHole) {
  const IndexedMesh urchin = testing::make_sea_urchin(18, 5);
  MoldOptions options;
  options.voxel_mm = 0.6;
  options.shell_thickness_mm = 2.0;
  options.vents.directions = 1000;
  options.check = false;  // overlapping boxes: no piece volume to expect
  const MoldResult r = run_moldgen(urchin, testing::make_layout(urchin, {}), options);
  ASSERT_GE(r.openings.size(), 2u) << "arms rising away from the centre need vents";
  EXPECT_EQ(r.openings.size(), 1 + r.vent_plan.vent_vertices.size());
  // Independent check of the shaking-cone rule: from every air trap, air reaches an opening
  // along surface paths that never descend steeper than the shaking angle.
  const IndexedMesh& s = r.analysis_surface_mm;
  std::vector<std::vector<std::uint32_t>> adj(s.positions.size());
  for (const Triangle& t : s.triangles)
    for (int k = 0; k < 3; ++k) adj[t[k]].push_back(t[(k + 1) % 3]);
  std::vector<std::uint32_t> openings{r.vent_plan.pour_vertex};
  openings.insert(openings.end(), r.vent_plan.vent_vertices.begin(),
                  r.vent_plan.vent_vertices.end());
  const double sin_a = std::sin(options.vents.shaking_angle_deg * M_PI / 180);
  const auto traps = air_trapping_maxima(s, r.up_mesh_frame);
  EXPECT_EQ(traps.size(), r.maxima);
  for (std::uint32_t m : traps) {
    std::vector<char> seen(s.positions.size(), 0);
    std::vector<std::uint32_t> stack{m};
    seen[m] = 1;
    bool reached = false;
    while (!stack.empty() && !reached) {
      const std::uint32_t w = stack.back();
      stack.pop_back();
      reached = std::find(openings.begin(), openings.end(), w) != openings.end();
      for (std::uint32_t u : adj[w]) {
        const Eigen::Vector3d d = s.positions[u] - s.positions[m];
        if (!seen[u] && d.dot(r.up_mesh_frame) >= -d.norm() * sin_a)
          seen[u] = 1, stack.push_back(u);
      }
    }
    EXPECT_TRUE(reached) << "air trap at " << s.positions[m].transpose() << " has no way out";
  }
  // Vent sockets stick up in the casting frame, and the mold is still one closed manifold.
  for (const MoldOpening& o : r.openings) EXPECT_GT(o.socket_top_z_mm, o.cavity_point_mm.z());
  const MeshCheckResult check = run_mesh_check(r.mold_mm, {.find_self_intersections = false});
  EXPECT_TRUE(check.watertight);
  EXPECT_TRUE(check.manifold);
  EXPECT_GT(r.vent_volume_ml, 0);
}

TEST(MoldGenerator, CutsMeetingAtAJunctionSplitTheMoldIntoPiecesAndStayManifold) {
  // Three meridians from pole to pole through equator points 120 degrees apart: three lunes.
  const IndexedMesh mesh = make_icosphere(10, 3);
  const auto cuts = testing::three_meridian_paths(mesh, 10);
  MoldOptions options;
  options.vents.directions = 200;
  // The pour socket inside one lune: a socket split three ways at a junction makes the lunes'
  // expected volumes (MoldGen's check, 5 %) depend on how the socket columns are attributed.
  options.vents.forced_up = Eigen::Vector3d(-1, 0, 0);
  const MoldResult r = run_moldgen(mesh, testing::make_layout_with_pieces(mesh, cuts), options);
  const MeshCheckResult check = run_mesh_check(r.mold_mm, {.find_self_intersections = false});
  EXPECT_TRUE(check.watertight);
  EXPECT_TRUE(check.manifold);
  EXPECT_EQ(check.degenerate_faces, 0u);
  ASSERT_EQ(r.piece_volumes_ml.size(), 3u) << "three lunes";
  EXPECT_EQ(check.components, 3u);
  // Lunes differ by the pour socket (split three ways) and the pegs on them, not by much.
  for (double v : r.piece_volumes_ml) EXPECT_GT(v, 0.5 * r.piece_volumes_ml[0]);
}

TEST(MoldGenerator, RejectsNegativeThicknessAndALayoutForAnotherMesh) {
  const IndexedMesh mesh = make_icosphere(10, 2);
  const CutLayout layout = testing::make_layout(mesh, {});
  MoldOptions bad;
  bad.shell_thickness_mm = -1;
  try {
    run_moldgen(mesh, layout, bad);
    ADD_FAILURE() << "negative thickness accepted";
  } catch (const UsageError& e) {
    // The library names the option's field; flexmold maps it to --thickness-mm (option_flags.h).
    EXPECT_NE(std::string(e.what()).find("shell_thickness_mm"), std::string::npos) << e.what();
  }
  const CutLayout other = testing::make_layout(make_icosphere(11, 2), {});
  try {
    run_moldgen(mesh, other, {});
    ADD_FAILURE() << "layout for another mesh accepted";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("another mesh"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace flexcast
