// `flexmold check` properties on tiny meshes built in code: each defect is found, counted and
// located, valid shapes pass, and exact volumes, areas and genera come out right.

#include "planner/check/mesh_check.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <boost/multiprecision/cpp_int.hpp>
#include <numbers>
#include <random>

#include "planner/check/self_intersection.h"
#include "planner/geometry/exact_predicates.h"
#include "tests/planner/helpers/test_meshes.h"

namespace flexcast {
namespace {

using ::testing::HasSubstr;

const CheckFinding* find(const std::vector<CheckFinding>& list, const std::string& key) {
  for (const CheckFinding& f : list)
    if (f.key == key) return &f;
  return nullptr;
}

TEST(MeshCheck, CubeIsValidWithExactVolumeAndArea) {
  const MeshCheckResult r = run_mesh_check(testing::make_cube(100));
  EXPECT_TRUE(r.valid()) << (r.errors.empty() ? "" : r.errors.front().message);
  EXPECT_TRUE(r.manifold);
  EXPECT_TRUE(r.watertight);
  EXPECT_TRUE(r.consistently_oriented);
  EXPECT_TRUE(r.outward);
  EXPECT_EQ(r.components, 1u);
  EXPECT_EQ(r.genus, 0);
  EXPECT_EQ(r.edges, 18u);
  EXPECT_DOUBLE_EQ(r.volume_ml, 1000.0);
  EXPECT_DOUBLE_EQ(r.area_cm2, 600.0);
  EXPECT_EQ(r.self_intersections, 0u);
  EXPECT_DOUBLE_EQ(r.bbox_mm.size().x(), 100.0);
}

TEST(MeshCheck, TorusHasGenusOneAndTheAnalyticVolume) {
  const double R = 40, r = 15;
  const MeshCheckResult result = run_mesh_check(testing::make_torus(R, r, 96, 48));
  EXPECT_TRUE(result.valid());
  EXPECT_EQ(result.genus, 1);
  const double exact_ml = 2 * std::numbers::pi * std::numbers::pi * R * r * r / 1000.0;
  EXPECT_NEAR(result.volume_ml, exact_ml, 0.01 * exact_ml);
}

TEST(MeshCheck, CoplanarNeighboursAreNotSelfIntersections) {
  // An icosphere before projection has many coplanar neighbours (subdivided flat faces).
  IndexedMesh flat = testing::make_icosphere(1.0, 0);
  const IndexedMesh sphere = testing::make_icosphere(50, 3);
  EXPECT_EQ(run_mesh_check(sphere).self_intersections, 0u);
  // A cube whose faces are split into fans around their centres: coplanar triangles sharing
  // edges and vertices.
  IndexedMesh cube = testing::make_cube(60);
  IndexedMesh split;
  split.positions = cube.positions;
  for (std::size_t f = 0; f < cube.triangles.size(); ++f) {
    const Triangle t = cube.triangles[f];
    split.positions.push_back((cube.positions[t[0]] + cube.positions[t[1]] + cube.positions[t[2]]) /
                              3.0);
    const auto c = static_cast<std::uint32_t>(split.positions.size() - 1);
    split.triangles.push_back({t[0], t[1], c});
    split.triangles.push_back({t[1], t[2], c});
    split.triangles.push_back({t[2], t[0], c});
  }
  const MeshCheckResult r = run_mesh_check(split);
  EXPECT_TRUE(r.valid()) << (r.errors.empty() ? "" : r.errors.front().message);
  EXPECT_DOUBLE_EQ(r.volume_ml, 216.0);
}

TEST(MeshCheck, OpenBoxHasOneHoleOfFourEdges) {
  const MeshCheckResult r = run_mesh_check(testing::make_open_box());
  EXPECT_FALSE(r.valid());
  EXPECT_FALSE(r.watertight);
  EXPECT_EQ(r.boundary_edges, 4u);
  EXPECT_EQ(r.boundary_loops, 1u);
  EXPECT_EQ(r.genus, 0);
  const CheckFinding* holes = find(r.errors, "holes");
  ASSERT_NE(holes, nullptr);
  EXPECT_EQ(holes->count, 1u);
  EXPECT_THAT(holes->message, HasSubstr("4 boundary edges"));
  EXPECT_THAT(holes->example, HasSubstr("edge ("));
}

TEST(MeshCheck, NonManifoldEdgeIsNamed) {
  const MeshCheckResult r = run_mesh_check(testing::make_non_manifold_edge());
  EXPECT_FALSE(r.manifold);
  EXPECT_EQ(r.non_manifold_edges, 1u);
  const CheckFinding* f = find(r.errors, "non_manifold_edges");
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(f->example, "edge (0, 1) shared by 3 faces");
  EXPECT_FALSE(r.genus.has_value());
}

TEST(MeshCheck, NonManifoldVertexIsNamed) {
  const MeshCheckResult r = run_mesh_check(testing::make_cubes_sharing_vertex());
  EXPECT_EQ(r.non_manifold_edges, 0u);
  EXPECT_EQ(r.non_manifold_vertices, 1u);
  const CheckFinding* f = find(r.errors, "non_manifold_vertices");
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(f->example, "vertex 7");
}

TEST(MeshCheck, FlippedFaceIsCountedAndLocated) {
  const MeshCheckResult r = run_mesh_check(testing::make_flipped_face());
  EXPECT_TRUE(r.orientable);
  EXPECT_FALSE(r.consistently_oriented);
  EXPECT_EQ(r.flipped_faces, 1u);
  const CheckFinding* f = find(r.errors, "flipped_faces");
  ASSERT_NE(f, nullptr);
  EXPECT_THAT(f->example, HasSubstr("face 0"));
}

TEST(MeshCheck, InsideOutMeshIsADefect) {
  IndexedMesh cube = testing::make_cube(10);
  for (Triangle& t : cube.triangles) std::swap(t[1], t[2]);
  const MeshCheckResult r = run_mesh_check(cube);
  EXPECT_TRUE(r.consistently_oriented);
  EXPECT_FALSE(r.outward);
  EXPECT_NE(find(r.errors, "inward_normals"), nullptr);
  EXPECT_DOUBLE_EQ(r.volume_ml, -1.0);
}

TEST(MeshCheck, OverlappingShellsIntersect) {
  const MeshCheckResult r = run_mesh_check(testing::make_overlapping_cubes());
  EXPECT_EQ(r.components, 2u);
  EXPECT_GT(r.self_intersections, 0u);
  const CheckFinding* f = find(r.errors, "self_intersections");
  ASSERT_NE(f, nullptr);
  EXPECT_THAT(f->example, HasSubstr("faces "));
}

TEST(MeshCheck, TwoDisjointComponentsAreADefectWithoutIntersections) {
  const MeshCheckResult r = run_mesh_check(testing::make_two_components());
  EXPECT_EQ(r.components, 2u);
  EXPECT_EQ(r.self_intersections, 0u);
  EXPECT_EQ(r.genus, 0);  // sum over components
  const CheckFinding* f = find(r.errors, "components");
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(f->count, 2u);
}

TEST(MeshCheck, SelfTouchingShapesAreFound) {
  // Two cubes touching face to face, with separate vertices: they touch along a square.
  const MeshCheckResult touching = run_mesh_check(
      testing::concatenate({testing::make_cube(), testing::make_cube(1.0, {1, 0.25, 0.25})}));
  EXPECT_GT(touching.self_intersections, 0u);
  // A sphere with one vertex pushed through to the other side: one component folding into itself.
  IndexedMesh dented = testing::make_icosphere(10, 2);
  dented.positions[0] = -1.5 * dented.positions[0];
  const MeshCheckResult folded = run_mesh_check(dented);
  EXPECT_EQ(folded.components, 1u);
  EXPECT_GT(folded.self_intersections, 0u);
}

TEST(MeshCheck, DegenerateAndNeedleTriangles) {
  IndexedMesh m = testing::make_cube(10);
  m.positions.push_back(m.positions[0]);
  m.triangles.push_back({0, 1, 1});  // repeated index
  const MeshCheckResult degenerate = run_mesh_check(m);
  const CheckFinding* f = find(degenerate.errors, "degenerate_faces");
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(f->example, "face 12");

  // A long thin box: its end faces are fine, the long faces have tiny angles -> warnings only.
  IndexedMesh needle = testing::make_cube(1);
  for (Eigen::Vector3d& p : needle.positions) p.x() *= 200;
  const MeshCheckResult thin = run_mesh_check(needle);
  EXPECT_TRUE(thin.valid());
  EXPECT_GT(thin.needle_faces, 0u);
  EXPECT_NE(find(thin.warnings, "needle_faces"), nullptr);
}

TEST(MeshCheck, SizeRangeAndFaceBudgetAreWarnings) {
  MeshCheckOptions options;
  options.face_budget = 100;
  const MeshCheckResult r =
      run_mesh_check(testing::make_icosphere(150, 2), options);  // 300 mm, 320 faces
  EXPECT_TRUE(r.valid());
  EXPECT_NE(find(r.warnings, "face_budget"), nullptr);
  const CheckFinding* size = find(r.warnings, "size_range");
  ASSERT_NE(size, nullptr);
  EXPECT_THAT(size->message, HasSubstr("outside the castable range 50-180 mm"));
}

/// The sign of orient3d's determinant in rationals, the reference the expansions must match.
int rational_orient3d(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                      const Eigen::Vector3d& d) {
  using Q = boost::multiprecision::cpp_rational;
  Q m[3][3];
  for (int k = 0; k < 3; ++k) {
    m[0][k] = Q(a[k]) - Q(d[k]);
    m[1][k] = Q(b[k]) - Q(d[k]);
    m[2][k] = Q(c[k]) - Q(d[k]);
  }
  const Q det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) +
                m[1][0] * (m[2][1] * m[0][2] - m[2][2] * m[0][1]) +
                m[2][0] * (m[0][1] * m[1][2] - m[0][2] * m[1][1]);
  return det > 0 ? -1 : (det < 0 ? 1 : 0);
}

TEST(ExactOrientation, MatchesRationalsOnCoplanarAndNearlyCoplanarPoints) {
  // Points on a tilted plane far from the origin (so the differences are not exact in double),
  // rounded onto it, exactly on it (edge midpoints of a quarter grid) or one ulp off: the
  // floating-point filter cannot decide these, the expansion arithmetic must, as rationals do.
  std::mt19937 random(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  int zeros = 0, decided = 0;
  for (int i = 0; i < 4000; ++i) {
    const double offset = i % 2 ? 1000.0 : 0.001;
    const Eigen::Vector3d origin(offset, -offset, 0.5 * offset);
    const Eigen::Vector3d u(1.0, 0.3, -0.7), v(-0.2, 1.0, 0.45);
    Eigen::Vector3d p[4];
    for (auto& q : p) q = origin + unit(random) * u + unit(random) * v;
    if (i % 3 == 0)  // on an eighth grid, exactly on z = x / 2 + y / 4
      for (auto& q : p) {
        q.x() = std::round(8 * q.x()) / 8;
        q.y() = std::round(8 * q.y()) / 8;
        q.z() = q.x() / 2 + q.y() / 4;
      }
    if (i % 5 == 0) p[3].z() = std::nextafter(p[3].z(), i % 10 ? 1e300 : -1e300);
    const int expected = rational_orient3d(p[0], p[1], p[2], p[3]);
    ASSERT_EQ(orient3d(p[0], p[1], p[2], p[3]), expected) << "case " << i;
    ASSERT_EQ(orient3d(p[1], p[0], p[2], p[3]), -expected) << "case " << i;
    (expected == 0 ? zeros : decided) += 1;
  }
  EXPECT_GT(zeros, 500);  // the exactly coplanar cases really are zero
  EXPECT_GT(decided, 2000);
}

/// A flat n x n grid of unit squares, each split along its diagonal, on z = x * zx + y * zy,
/// plus three loose coplanar triangles: one inside a grid triangle, one across a diagonal, one
/// whose corner touches a grid edge. Exactly 1 + 2 + 2 pairs intersect.
IndexedMesh flat_grid_with_overlaps(double zx, double zy) {
  IndexedMesh m;
  const int n = 10;
  auto at = [&](double x, double y) {
    m.positions.emplace_back(x, y, x * zx + y * zy);
    return static_cast<std::uint32_t>(m.positions.size() - 1);
  };
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) at(i, j);
  auto grid = [&](int i, int j) { return static_cast<std::uint32_t>(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      m.triangles.push_back({grid(i, j), grid(i + 1, j), grid(i + 1, j + 1)});
      m.triangles.push_back({grid(i, j), grid(i + 1, j + 1), grid(i, j + 1)});
    }
  m.triangles.push_back({at(2.5, 2.125), at(2.875, 2.125), at(2.875, 2.5)});  // inside, 1 pair
  m.triangles.push_back({at(5.25, 5.125), at(5.75, 5.5), at(5.25, 5.75)});    // across, 2 pairs
  m.triangles.push_back({at(1.5, 7.0), at(1.75, 7.25), at(1.875, 7.125)});    // touching, 2 pairs
  return m;
}

TEST(SelfIntersection, CoplanarOverlapsInFlatRegionsAreCountedExactly) {
  // Axis-aligned (the zero-column shortcut) and tilted (expansion arithmetic) flat regions: the
  // grid's own coplanar neighbours never count, a triangle lying inside another without any edge
  // crossing does, and so does a corner touching an edge.
  for (const auto& [zx, zy] : {std::pair{0.0, 0.0}, std::pair{0.5, 0.25}, std::pair{-0.375, 1.5}}) {
    const IndexedMesh m = flat_grid_with_overlaps(zx, zy);
    const SelfIntersectionResult r =
        find_self_intersections(m, std::vector<bool>(m.triangles.size(), false));
    EXPECT_EQ(r.pair_count, 5u) << "plane z = " << zx << " x + " << zy << " y";
    for (const auto& [i, j] : r.pairs)
      EXPECT_GE(j, 200u) << "grid faces " << i << " and " << j << " intersect";
  }
}

}  // namespace
}  // namespace flexcast
