// repair_mesh on defects built in code: each result passes the check, keeps the volume where the
// input was closed, and stays on the valid input.

#include "planner/repair/repair_mesh.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <set>

#include "planner/repair/local_rebuild.h"
#include "tests/planner/helpers/test_meshes.h"

namespace flexcast {
namespace {

using testing::make_cube;
using testing::make_icosphere;

IndexedMesh scaled(IndexedMesh mesh, double factor) {
  scale_in_place(mesh, factor);
  return mesh;
}

double sphere_volume_ml(const IndexedMesh& sphere) {
  return run_mesh_check(sphere).volume_ml;
}

// Every error key of the result's check, for a readable failure.
std::string defects(const RepairResult& r) {
  std::string keys = r.failure;
  for (const CheckFinding& e : r.after.errors) keys += " " + e.key;
  return keys;
}

bool has_change(const RepairResult& r, const std::string& key) {
  for (const RepairChange& c : r.changes)
    if (c.key == key) return true;
  return false;
}

// A torus whose tube shrinks to one point at ring 0: that vertex has two fans of faces.
IndexedMesh make_pinched_torus() {
  IndexedMesh torus = testing::make_torus(30, 10, 48, 24);
  const std::uint32_t pinch = 0;
  torus.positions[pinch] = Eigen::Vector3d(30, 0, 0);
  IndexedMesh out{torus.positions, {}};
  for (Triangle t : torus.triangles) {
    for (std::uint32_t& v : t)
      if (v < 24) v = pinch;
    if (t[0] != t[1] && t[1] != t[2] && t[0] != t[2]) out.triangles.push_back(t);
  }
  return out;
}

TEST(RepairMesh, ValidMeshIsReturnedUnchanged) {
  const IndexedMesh sphere = make_icosphere(30, 3);
  const RepairResult r = repair_mesh(sphere);
  ASSERT_TRUE(r.repaired) << defects(r);
  EXPECT_FALSE(r.changed);
  EXPECT_TRUE(r.changes.empty());
  ASSERT_EQ(r.mesh.triangles, sphere.triangles);
  ASSERT_EQ(r.mesh.positions.size(), sphere.positions.size());
  for (std::size_t v = 0; v < sphere.positions.size(); ++v)
    EXPECT_EQ(r.mesh.positions[v], sphere.positions[v]);
}

TEST(RepairMesh, OverlappingCubesBecomeTheirUnion) {
  const IndexedMesh cubes = scaled(testing::make_overlapping_cubes(), 60);
  const RepairResult r = repair_mesh(cubes);
  ASSERT_TRUE(r.repaired) << defects(r);
  EXPECT_GT(r.before.self_intersections, 0u);
  EXPECT_TRUE(r.rebuilt);
  EXPECT_EQ(r.after.components, 1u);
  // Union of [0,1]^3 and [0.5,1.5]x[0.25,1.25]^2: 2 - 0.5 * 0.75 * 0.75, at 60 mm.
  const double union_ml = (2 - 0.5 * 0.75 * 0.75) * 216.0;
  EXPECT_NEAR(r.after.volume_ml, union_ml, 0.01 * union_ml);
}

TEST(RepairMesh, OverlappingSpheresStayWithinTheDeviationBound) {
  IndexedMesh b = make_icosphere(30, 4);
  for (Eigen::Vector3d& p : b.positions) p.x() += 25;
  const IndexedMesh spheres = testing::concatenate({make_icosphere(30, 4), b});
  const RepairResult r = repair_mesh(spheres);
  ASSERT_TRUE(r.repaired) << defects(r);
  EXPECT_TRUE(r.rebuilt);
  EXPECT_GT(r.deviation.samples, 1000u);
  EXPECT_LE(r.deviation.p99_mm, 0.05) << "max " << r.deviation.max_mm << ", voxel " << r.voxel_mm;
  // Where the shells meet, the contour rounds the crease by a fraction of a voxel.
  EXPECT_LE(r.deviation.max_mm, 0.5 * r.voxel_mm) << "p99 " << r.deviation.p99_mm;
  // Rebuilt back towards the input's budget, not left at the contour's millions of faces.
  EXPECT_LT(r.after.faces, 4 * spheres.triangles.size());
}

TEST(RepairMesh, OpenBoxIsClosedAndItsHoleReported) {
  const IndexedMesh box = scaled(testing::make_open_box(), 60);
  const RepairResult r = repair_mesh(box);
  ASSERT_TRUE(r.repaired) << defects(r);
  ASSERT_EQ(r.holes.size(), 1u);
  EXPECT_EQ(r.holes[0].boundary_edges, 4u);
  EXPECT_NEAR(r.holes[0].perimeter_mm, 240, 1e-9);
  EXPECT_NEAR(r.holes[0].area_mm2, 3600, 1e-6);
  EXPECT_FALSE(r.rebuilt);
  EXPECT_NEAR(r.after.volume_ml, 216, 1e-6);
  EXPECT_EQ(r.deviation.max_mm, 0);  // the input's faces are kept as they are
}

TEST(RepairMesh, SphereWithAHoleIsClosed) {
  IndexedMesh sphere = make_icosphere(30, 3);
  std::vector<Triangle> kept;
  for (const Triangle& t : sphere.triangles)
    if ((sphere.positions[t[0]] + sphere.positions[t[1]] + sphere.positions[t[2]]).z() / 3 < 25)
      kept.push_back(t);
  const std::size_t removed = sphere.triangles.size() - kept.size();
  ASSERT_GT(removed, 6u);
  sphere.triangles = kept;
  const RepairResult r = repair_mesh(sphere);
  ASSERT_TRUE(r.repaired) << defects(r);
  EXPECT_EQ(r.before.boundary_loops, 1u);
  ASSERT_EQ(r.holes.size(), 1u);
  EXPECT_GT(r.holes[0].span_mm, 20);  // the cap's rim, about 2 * sqrt(30^2 - 25^2) = 33 mm across
  EXPECT_LT(r.holes[0].span_mm, 40);
  EXPECT_TRUE(r.after.watertight);
  EXPECT_TRUE(has_change(r, "holes_closed"));
}

TEST(RepairMesh, FlippedPatchIsReoriented) {
  const IndexedMesh sphere = make_icosphere(30, 3);
  IndexedMesh flipped = sphere;
  std::size_t turned = 0;
  for (Triangle& t : flipped.triangles)
    if ((flipped.positions[t[0]] + flipped.positions[t[1]] + flipped.positions[t[2]]).z() / 3 >
        20) {
      std::swap(t[1], t[2]);
      ++turned;
    }
  const RepairResult r = repair_mesh(flipped);
  ASSERT_TRUE(r.repaired) << defects(r);
  EXPECT_EQ(r.before.flipped_faces, turned);
  EXPECT_EQ(r.after.flipped_faces, 0u);
  EXPECT_FALSE(r.rebuilt);
  EXPECT_NEAR(r.after.volume_ml, sphere_volume_ml(sphere), 1e-9 * sphere_volume_ml(sphere));
}

TEST(RepairMesh, InwardMeshIsTurnedOutward) {
  IndexedMesh sphere = make_icosphere(30, 3);
  const double volume = sphere_volume_ml(sphere);
  for (Triangle& t : sphere.triangles) std::swap(t[1], t[2]);
  const RepairResult r = repair_mesh(sphere);
  ASSERT_TRUE(r.repaired) << defects(r);
  EXPECT_LT(r.before.volume_ml, 0);
  EXPECT_NEAR(r.after.volume_ml, volume, 1e-9 * volume);
}

TEST(RepairMesh, NonManifoldVertexIsSplit) {
  const IndexedMesh pinched = make_pinched_torus();
  const RepairResult r = repair_mesh(pinched);
  EXPECT_EQ(r.before.non_manifold_vertices, 1u);
  ASSERT_TRUE(r.repaired) << defects(r);
  EXPECT_TRUE(has_change(r, "non_manifold_split"));
  EXPECT_EQ(r.after.non_manifold_vertices, 0u);
  EXPECT_NEAR(r.after.volume_ml, r.before.volume_ml, 0.01 * r.before.volume_ml);
}

TEST(RepairMesh, FoldIsCutOutAndPatchedKeepingEveryOtherFace) {
  // One vertex of a sphere dragged across its neighbour: its fan folds over the faces beside it
  // (a local self-intersection, as in the defective scans). Only the fold and a ring around it
  // may change; every other face stays the input's own, so the deviation is zero there.
  IndexedMesh sphere = make_icosphere(30, 3);
  const Triangle t0 = sphere.triangles[0];
  sphere.positions[t0[0]] += 1.6 * (sphere.positions[t0[1]] - sphere.positions[t0[0]]);
  const RepairResult r = repair_mesh(sphere);
  EXPECT_GT(r.before.self_intersections, 0u);
  ASSERT_TRUE(r.repaired) << defects(r);
  EXPECT_TRUE(has_change(r, "intersections_cut"));
  EXPECT_FALSE(r.rebuilt);
  EXPECT_NEAR(static_cast<double>(r.after.faces), static_cast<double>(sphere.triangles.size()),
              40.0);
  EXPECT_NEAR(r.after.volume_ml, r.before.volume_ml, 0.01 * r.before.volume_ml);
  EXPECT_TRUE(r.deviation_within_bound) << r.deviation.max_mm;
  EXPECT_LT(r.deviation.max_mm, 1e-9);  // kept faces are the input's, untouched
  // Every input face but the cut ones is still there, corner for corner.
  std::set<std::array<double, 9>> kept;
  for (const Triangle& t : r.mesh.triangles) {
    std::array<double, 9> key;
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 3; ++c) key[3 * k + c] = r.mesh.positions[t[k]][c];
    kept.insert(key);
  }
  std::size_t found = 0;
  for (const Triangle& t : sphere.triangles) {
    std::array<double, 9> key;
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 3; ++c) key[3 * k + c] = sphere.positions[t[k]][c];
    found += kept.count(key);
  }
  EXPECT_GT(found, sphere.triangles.size() - 40);
}

TEST(RepairMesh, CuttingOverlappingShellsFailsAndLeavesTheMeshAsItWas) {
  // Two cubes through each other: cutting their crossing faces leaves two pieces (or holes that
  // patches cannot close without meeting), never their union; the mesh must come back untouched
  // so the level-set rebuild starts from the input.
  const IndexedMesh cubes = scaled(testing::make_overlapping_cubes(), 30);
  IndexedMesh mesh = cubes;
  std::vector<std::uint8_t> flags(mesh.triangles.size(), 3);
  const repair::LocalRebuildResult cut = repair::cut_and_patch_conflicts(mesh, flags);
  EXPECT_FALSE(cut.ok);
  EXPECT_FALSE(cut.failure.empty());
  EXPECT_EQ(mesh.triangles, cubes.triangles);
  EXPECT_EQ(mesh.positions, cubes.positions);
  EXPECT_EQ(flags, std::vector<std::uint8_t>(cubes.triangles.size(), 3));
}

TEST(RepairMesh, FinOnAnEdgeIsRemoved) {
  const IndexedMesh fin = scaled(testing::make_non_manifold_edge(), 60);
  const RepairResult r = repair_mesh(fin);
  EXPECT_EQ(r.before.non_manifold_edges, 1u);
  ASSERT_TRUE(r.repaired) << defects(r);
  EXPECT_NEAR(r.after.volume_ml, 216, 0.01 * 216);
  EXPECT_EQ(r.after.faces, 12u);
}

TEST(RepairMesh, FloatingDebrisIsDropped) {
  const IndexedMesh sphere = make_icosphere(30, 3);
  const IndexedMesh scene =
      testing::concatenate({sphere, make_cube(1.0, Eigen::Vector3d(50, 0, 0))});
  const RepairResult r = repair_mesh(scene);
  ASSERT_TRUE(r.repaired) << defects(r);
  EXPECT_EQ(r.before.components, 2u);
  EXPECT_EQ(r.after.components, 1u);
  EXPECT_EQ(r.after.faces, sphere.triangles.size());
  EXPECT_NEAR(r.after.volume_ml, sphere_volume_ml(sphere), 1e-9 * sphere_volume_ml(sphere));
}

TEST(RepairMesh, KeepComponentsRefusesPiecesThatStayApart) {
  const IndexedMesh scene =
      testing::concatenate({make_icosphere(30, 3), make_cube(5.0, Eigen::Vector3d(50, 0, 0))});
  RepairOptions options;
  options.keep_components = true;
  const RepairResult r = repair_mesh(scene, options);
  EXPECT_FALSE(r.repaired);
  EXPECT_NE(r.failure.find("separate solids"), std::string::npos) << r.failure;
}

TEST(RepairMesh, HoleTooLargeToCloseIsRefused) {
  const RepairResult r = repair_mesh(testing::make_hemisphere(30, 3));
  EXPECT_FALSE(r.repaired);
  EXPECT_NE(r.failure.find("too large"), std::string::npos) << r.failure;
}

}  // namespace
}  // namespace flexcast
