// Issue 23: the printed mold opens where the layout says and comes apart into its pieces. Every
// case checks with the independent probe of mold_test_support (mold faces and mesh edges only),
// besides MoldGen's own check (which throws InvalidMold when it fails).

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "planner/errors.h"
#include "planner/moldgen/distance_field.h"
#include "planner/moldgen/mold_generator.h"
#include "planner/moldgen/mold_geometry.h"
#include "tests/planner/helpers/test_meshes.h"
#include "tests/planner/moldgen/mold_test_support.h"

namespace flexcast {
namespace {

double sum_ml(const MoldResult& r) {
  double total = 0;
  for (const PrintedPiece& p : r.pieces) total += p.volume_ml;
  return total;
}

void expect_every_cut_open(const MoldResult& r, const IndexedMesh& mesh, const CutLayout& layout,
                           double wall_mm) {
  const testing::CutProbe probe = testing::probe_cuts(r.mold_mm, r.rotation, mesh, layout, wall_mm);
  EXPECT_EQ(probe.closed_stations, 0u)
      << probe.open_mm << " of " << probe.length_mm << " mm open; first closed on cut "
      << probe.first_closed_cut << " at " << probe.first_closed_mm.transpose();
  for (const CutOpening& c : r.cut_openings)
    EXPECT_NEAR(c.open_length_mm, c.length_mm, 1e-9) << "cut " << c.cut;
}

// The equator ring of a latitude-longitude sphere, pour hole on the equator (casting up = +x):
// two mirror-image hemispheres, each with half the funnel socket.
TEST(MoldCuts, SphereCutAtTheEquatorComesApartInTwoEqualHemispheres) {
  const int rings = 24, segments = 48;
  const IndexedMesh mesh = testing::make_uv_sphere(12, rings, segments);
  std::vector<std::uint32_t> equator;
  for (int s = 0; s <= segments; ++s)
    equator.push_back(static_cast<std::uint32_t>(1 + (rings / 2 - 1) * segments + s % segments));
  const CutLayout layout = testing::make_layout_with_pieces(mesh, {equator});
  ASSERT_EQ(layout.pieces, 2u);
  MoldOptions options;
  options.vents.directions = 200;
  options.vents.forced_up = Eigen::Vector3d(1, 0, 0);
  const MoldResult r = run_moldgen(mesh, layout, options);
  ASSERT_EQ(r.pieces.size(), 2u);
  EXPECT_NE(r.pieces[0].piece, r.pieces[1].piece);
  EXPECT_NEAR(r.pieces[0].volume_ml, r.pieces[1].volume_ml, 0.02 * r.pieces[0].volume_ml);
  for (const PrintedPiece& p : r.pieces)
    EXPECT_NEAR(p.volume_ml, p.expected_volume_ml, 0.05 * p.expected_volume_ml);
  expect_every_cut_open(r, mesh, layout, options.shell_thickness_mm);
}

// A loop around a cube's sides that steps up two cells and back down on two faces: four 90
// degree turns inside faces, four crossings of 90 degree edges; top and bottom come apart.
TEST(MoldCuts, CubeCutAlongAPathWithRightAngleTurnsIsOpenAtTheTurns) {
  const int n = 10;
  const double size = 30;
  const IndexedMesh mesh = testing::make_grid_cube(size, n);
  auto vertex_at = [&](int x, int y, int z) {
    const Eigen::Vector3d p = size / n * Eigen::Vector3d(x, y, z);
    for (std::uint32_t v = 0; v < mesh.positions.size(); ++v)
      if ((mesh.positions[v] - p).norm() < 1e-9) return v;
    throw std::runtime_error("no grid vertex");
  };
  // Around the sides at height 5 (cells), counter-clockwise, with a step to height 7 on y = 0.
  std::vector<std::array<int, 3>> corners{{0, 0, 5},  {3, 0, 5},   {3, 0, 7},  {7, 0, 7}, {7, 0, 5},
                                          {10, 0, 5}, {10, 10, 5}, {0, 10, 5}, {0, 0, 5}};
  std::vector<std::uint32_t> path{vertex_at(0, 0, 5)};
  std::vector<Eigen::Vector3d> turns;
  for (std::size_t i = 1; i < corners.size(); ++i) {
    std::array<int, 3> c = corners[i - 1];
    while (c != corners[i]) {
      for (int k = 0; k < 3; ++k) c[k] += (corners[i][k] > c[k]) - (corners[i][k] < c[k]);
      path.push_back(vertex_at(c[0], c[1], c[2]));
    }
    if (i >= 1 && i <= 4) turns.push_back(mesh.positions[path.back()]);
  }
  const CutLayout layout = testing::make_layout_with_pieces(mesh, {path});
  ASSERT_EQ(layout.pieces, 2u);
  MoldOptions options;
  options.vents.directions = 200;
  options.vents.forced_up = Eigen::Vector3d(0, 0, 1);
  const MoldResult r = run_moldgen(mesh, layout, options);
  EXPECT_EQ(r.pieces.size(), 2u);
  expect_every_cut_open(r, mesh, layout, options.shell_thickness_mm);
  for (const Eigen::Vector3d& q : turns)
    EXPECT_TRUE(testing::open_through_wall(r.mold_mm, r.rotation, q, Eigen::Vector3d(0, -1, 0),
                                           options.shell_thickness_mm))
        << "closed at the turn " << q.transpose();
}

// Three meridians from pole to pole: junctions of three cuts at both poles.
TEST(MoldCuts, JunctionOfThreeCutsIsOpenAtItsCentre) {
  const IndexedMesh mesh = testing::make_icosphere(10, 3);
  const auto cuts = testing::three_meridian_paths(mesh, 10);
  const CutLayout layout = testing::make_layout_with_pieces(mesh, cuts);
  ASSERT_EQ(layout.pieces, 3u);
  MoldOptions options;
  options.vents.directions = 200;
  options.vents.forced_up =
      Eigen::Vector3d(-1, 0, 0);  // pour socket inside one lune, off every cut
  const MoldResult r = run_moldgen(mesh, layout, options);
  EXPECT_EQ(r.pieces.size(), 3u);
  expect_every_cut_open(r, mesh, layout, options.shell_thickness_mm);
  for (std::uint32_t pole : {cuts[0].front(), cuts[0].back()})
    EXPECT_TRUE(testing::open_through_wall(r.mold_mm, r.rotation, mesh.positions[pole],
                                           mesh.positions[pole], options.shell_thickness_mm))
        << "junction at " << mesh.positions[pole].transpose() << " is closed";
  EXPECT_NEAR(sum_ml(r), r.pieces[0].volume_ml + r.pieces[1].volume_ml + r.pieces[2].volume_ml,
              1e-12);
}

// Three smooth meridians from pole to antipode, as the Unfolder's smoothing writes them: points
// inside faces (kNoCutVertex) every 0.4 mm, the faces under them, the poles mesh vertices. Their
// longitudes are off the icosphere's edges; each lune between two of them is a piece.
TEST(MoldCuts, JunctionOfThreeSmoothCurvesIsOpenAtItsCentre) {
  const double radius_mm = 10;
  const IndexedMesh mesh = testing::make_icosphere(radius_mm, 3);
  const testing::PoleFrame poles = testing::pole_frame(mesh);
  const Eigen::Vector3d &b1 = poles.b1, &b2 = poles.b2;
  const double offset = 0.37;  // radians: no meridian along the mesh's edges
  const auto meridian = [&](double longitude) {
    return std::cos(longitude) * b1 + std::sin(longitude) * b2;
  };
  CutLayout layout = testing::make_layout(mesh, {});
  for (std::uint32_t k = 0; k < 3; ++k) {
    Cut cut = testing::smooth_meridian_cut(mesh, poles, radius_mm,
                                           offset + 2 * std::numbers::pi * k / 3, 0.4);
    cut.id = k;
    cut.patches = {static_cast<std::int32_t>(k), static_cast<std::int32_t>((k + 1) % 3)};
    layout.total_cut_length_mm += cut.length_mm;
    layout.cuts.push_back(cut);
  }
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {  // the lune of the face's centre
    const Triangle& t = mesh.triangles[f];
    const Eigen::Vector3d c = mesh.positions[t[0]] + mesh.positions[t[1]] + mesh.positions[t[2]];
    const double longitude = std::atan2(c.dot(b2), c.dot(b1)) - offset;
    const double turn = std::fmod(longitude + 4 * std::numbers::pi, 2 * std::numbers::pi);
    layout.piece_of_face[f] = static_cast<std::int32_t>(turn / (2 * std::numbers::pi / 3));
  }
  layout.pieces = 3;
  MoldOptions options;
  options.vents.directions = 200;
  options.vents.forced_up = meridian(offset + std::numbers::pi / 3);  // mid-lune, off every cut
  const MoldResult r = run_moldgen(mesh, layout, options);  // throws if its own check fails
  ASSERT_EQ(r.pieces.size(), 3u);
  for (const PrintedPiece& p : r.pieces)
    EXPECT_NEAR(p.volume_ml, p.expected_volume_ml, 0.05 * p.expected_volume_ml);
  expect_every_cut_open(r, mesh, layout, options.shell_thickness_mm);
  for (std::uint32_t pole : {poles.north, poles.south})
    EXPECT_TRUE(testing::open_through_wall(r.mold_mm, r.rotation, mesh.positions[pole],
                                           mesh.positions[pole], options.shell_thickness_mm))
        << "junction at " << mesh.positions[pole].transpose() << " is closed";
}

// A U extruded along z: two arms 3 mm apart (closer than two walls) on a base, cut across the
// middle of the base (bottom, groove floor, top, front). Above the groove floor the cut's sheet
// splits the groove's TPU, but in front of and behind the groove the walls of the two arms are one
// solid that no sheet along the cut reaches: only the medial split between the facing arms keeps
// the halves apart. Each half's expected TPU counts the groove, where the arms' walls overlap,
// once.
IndexedMesh make_u_block(double width_mm, double arm_mm, double base_mm, double height_mm,
                         double depth_mm) {
  const double w = width_mm, a = arm_mm, b = base_mm, h = height_mm, m = 0.5 * width_mm;
  const std::vector<Eigen::Vector2d> outline{{0, 0},     {m, 0}, {w, 0}, {w, b}, {w, h}, {w - a, h},
                                             {w - a, b}, {m, b}, {a, b}, {a, h}, {0, h}, {0, b}};
  IndexedMesh mesh;
  const auto n = static_cast<std::uint32_t>(outline.size());
  for (double z : {0.0, depth_mm})
    for (const Eigen::Vector2d& q : outline) mesh.positions.emplace_back(q.x(), q.y(), z);
  for (std::uint32_t i = 0; i < n; ++i) {  // side walls, outward for a counter-clockwise outline
    const std::uint32_t j = (i + 1) % n;
    mesh.triangles.push_back({i, j, n + j});
    mesh.triangles.push_back({i, n + j, n + i});
  }
  // Caps: base halves (fans from the outer corners), then the two arms.
  const std::vector<Triangle> cap{{0, 1, 7}, {0, 7, 8},  {0, 8, 11},  {2, 3, 6}, {2, 6, 7},
                                  {2, 7, 1}, {11, 8, 9}, {11, 9, 10}, {3, 4, 5}, {3, 5, 6}};
  for (const Triangle& t : cap) {
    mesh.triangles.push_back({t[0], t[2], t[1]});              // bottom, facing -z
    mesh.triangles.push_back({n + t[0], n + t[1], n + t[2]});  // top, facing +z
  }
  return mesh;
}

TEST(MoldCuts, UShapeArmsFacingAcrossAGrooveComeApartAlongTheMedialSplit) {
  const double width = 16, arm = 6.5, depth = 10;
  const IndexedMesh mesh = make_u_block(width, arm, 6, 16, depth);
  ASSERT_NEAR(signed_volume_ml(mesh), (16 * 6 + 2 * 6.5 * 10) * depth / 1000, 1e-9);
  const std::uint32_t n = 12;
  const CutLayout layout = testing::make_layout_with_pieces(mesh, {{1, 7, n + 7, n + 1, 1}});
  ASSERT_EQ(layout.pieces, 2u);
  MoldOptions options;
  options.vents.directions = 200;
  options.vents.forced_up = Eigen::Vector3d(0, -1, 0);  // pour hole under the base, on the cut
  options.pegs = false;
  options.check = false;  // the test looks at the pieces itself
  const MoldResult r = run_moldgen(mesh, layout, options);
  std::string failures;
  for (const std::string& f : r.check_failures) failures += "\n  " + f;
  ASSERT_EQ(r.pieces.size(), 2u) << "the arms' walls are one component:" << failures;
  EXPECT_NE(r.pieces[0].piece, r.pieces[1].piece);
  for (const PrintedPiece& p : r.pieces)
    EXPECT_NEAR(p.volume_ml, p.expected_volume_ml, 0.05 * p.expected_volume_ml);
  EXPECT_TRUE(r.check_failures.empty()) << failures;
  expect_every_cut_open(r, mesh, layout, options.shell_thickness_mm);
}

// A cut gap narrower than a voxel cannot be carved: MoldGen must refuse to write that mold and
// say which cut is closed and where.
// A fin whose faces meet at 11 degrees (the knight's knife edge, issue 23), cut along its ridge,
// down its ends and along the middle of its base (the ridge rises to its middle, where the pour
// hole's socket stands on the cut): for the top 1.7 mm it is thinner than two
// voxels, so the sampled object starts a millimetre under the ridge and the TPU wraps round the
// tip. The sheet must reach down to where the object is resolved, or the halves stay one piece.
TEST(MoldCuts, KnifeEdgeFinCutAlongItsRidgeComesApartInTwoHalves) {
  const double length = 20, height = 14,
               half_width = height * std::tan(5.5 * std::numbers::pi / 180);
  const int sections = 5;
  IndexedMesh mesh;
  for (int i = 0; i < sections; ++i) {
    const double x = length * i / (sections - 1);
    const double ridge =
        height + 0.5 * (2 - std::abs(i - 2));  // highest in the middle: the pour hole's socket
    for (const Eigen::Vector3d& p :
         {Eigen::Vector3d(x, 0, ridge), Eigen::Vector3d(x, -half_width, 0),
          Eigen::Vector3d(x, half_width, 0), Eigen::Vector3d(x, 0, 0)})
      mesh.positions.push_back(p);
  }
  const auto at = [](int i, int k) {
    return static_cast<std::uint32_t>(4 * i + k);
  };  // k: apex, left, right, middle
  const Eigen::Vector3d inside(0.5 * length, 0, 0.3 * height);
  const auto add = [&](std::uint32_t a, std::uint32_t b,
                       std::uint32_t c) {  // outward whatever the order
    const Eigen::Vector3d &pa = mesh.positions[a], &pb = mesh.positions[b], &pc = mesh.positions[c];
    const bool out = (pb - pa).cross(pc - pa).dot((pa + pb + pc) / 3 - inside) > 0;
    mesh.triangles.push_back(out ? Triangle{a, b, c} : Triangle{a, c, b});
  };
  for (int i = 0; i + 1 < sections; ++i)
    for (const auto& [k0, k1] :
         {std::pair{0, 1}, std::pair{0, 2}, std::pair{1, 3}, std::pair{3, 2}}) {
      add(at(i, k0), at(i + 1, k0), at(i + 1, k1));
      add(at(i, k0), at(i + 1, k1), at(i, k1));
    }
  for (int i : {0, sections - 1})
    add(at(i, 0), at(i, 1), at(i, 3)), add(at(i, 0), at(i, 3), at(i, 2));
  std::vector<std::uint32_t> loop;
  for (int i = 0; i < sections; ++i) loop.push_back(at(i, 0));
  for (int i = sections - 1; i >= 0; --i) loop.push_back(at(i, 3));
  loop.push_back(at(0, 0));
  const CutLayout layout = testing::make_layout_with_pieces(mesh, {loop});
  ASSERT_EQ(layout.pieces, 2u);
  MoldOptions options;
  options.vents.directions = 100;
  options.vents.forced_up = Eigen::Vector3d(0, 0, 1);
  options.pegs = false;
  options.check = false;  // the test looks at the pieces itself
  const MoldResult r = run_moldgen(mesh, layout, options);
  ASSERT_LT(2 * half_width * 1.7 / height, 2 * r.voxel_mm)
      << "the fin's top must be thinner than two voxels";
  std::string failures;
  for (const std::string& f : r.check_failures) failures += "\n  " + f;
  ASSERT_EQ(r.pieces.size(), 2u) << "the halves are one mold component:" << failures;
  EXPECT_NE(r.pieces[0].piece, r.pieces[1].piece);
  EXPECT_NEAR(r.pieces[0].volume_ml, r.pieces[1].volume_ml, 0.02 * r.pieces[0].volume_ml);
  for (const PrintedPiece& p : r.pieces)
    EXPECT_NEAR(p.volume_ml, p.expected_volume_ml, 0.05 * p.expected_volume_ml);
  EXPECT_TRUE(r.check_failures.empty()) << failures;
}

TEST(MoldCuts, ACutNarrowerThanAVoxelIsCaughtByMoldGensOwnCheck) {
  const int rings = 16, segments = 32;
  IndexedMesh mesh = testing::make_uv_sphere(10, rings, segments);
  for (Eigen::Vector3d& p : mesh.positions) p.z() += 0.15;  // the cut between two voxel layers
  std::vector<std::uint32_t> equator;
  for (int s = 0; s <= segments; ++s)
    equator.push_back(static_cast<std::uint32_t>(1 + (rings / 2 - 1) * segments + s % segments));
  const CutLayout layout = testing::make_layout_with_pieces(mesh, {equator});
  MoldOptions options;
  options.vents.directions = 100;
  options.pegs = false;
  options.voxel_mm = 0.3;
  options.cut_gap_mm = 0.12;
  options.widen_gap_to_voxel = false;  // carve the gap as asked, too narrow for the voxels
  options.cut_angle_deg = 0;
  try {
    run_moldgen(mesh, layout, options);
    ADD_FAILURE() << "a 0.12 mm gap at 0.3 mm voxels was written";
  } catch (const InvalidMold& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("cut 0 is closed at"), std::string::npos) << what;
    EXPECT_NE(what.find("mm in the mold frame"), std::string::npos) << what;
    EXPECT_EQ(e.exit_code(), kExitInvalidMesh);
  }
  options.check = false;
  const MoldResult r = run_moldgen(mesh, layout, options);
  EXPECT_LT(r.cut_openings.at(0).open_length_mm, 0.5 * r.cut_openings.at(0).length_mm);
  const testing::CutProbe probe =
      testing::probe_cuts(r.mold_mm, r.rotation, mesh, layout, options.shell_thickness_mm);
  EXPECT_GT(probe.closed_stations, probe.stations / 2)
      << "the independent probe sees the closed cut too";
}

}  // namespace
}  // namespace flexcast
