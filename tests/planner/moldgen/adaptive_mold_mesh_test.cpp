// Lean mold meshes by bounded adaptive contouring (issue 18): OpenVDB merges voxels where the
// wall's normals agree, the merged points go onto the zero level and the blocks of any triangle
// still farther than the tolerance from it are meshed again finer; the slots keep every voxel.
// The mold at MoldOptions::mesh_tolerance_mm 0.05 against the same mold at 0 (every voxel): far
// fewer triangles, within 0.05 mm of the full-resolution iso-surface both ways, closed and
// manifold, the cut still open as wide.

#include <gtest/gtest.h>

#include "planner/check/mesh_check.h"
#include "planner/errors.h"
#include "planner/moldgen/distance_field.h"
#include "planner/moldgen/mold_generator.h"
#include "tests/planner/helpers/test_meshes.h"
#include "tests/planner/moldgen/mold_expectations.h"
#include "tests/planner/moldgen/mold_test_support.h"

namespace flexcast {
namespace {

constexpr double kTargetDistanceMm = 0.05;   // issue 18, both ways (the tolerance asked)
constexpr double kMeasuredDistanceMm = 0.1;  // unbounded adaptive contour (detail mask test)

// The EquatorCutSphere molded at MoldOptions::mesh_tolerance_mm kTargetDistanceMm (its full mold:
// tolerance 0).
const testing::RemoldedSphere& adaptive_case() {
  static const testing::RemoldedSphere c = [] {
    MoldOptions options = testing::equator_cut_sphere().options;
    options.mesh_tolerance_mm = kTargetDistanceMm;
    return testing::remold_equator_cut_sphere(options);
  }();
  return c;
}

TEST(AdaptiveMoldMesh, HasFewerTrianglesNearTheFullSurfaceBothWays) {
  const testing::RemoldedSphere& c = adaptive_case();
  EXPECT_LT(c.lean.mold_mm.triangles.size(), c.sphere.full.mold_mm.triangles.size() / 2)
      << c.lean.mold_mm.triangles.size() << " of " << c.sphere.full.mold_mm.triangles.size();
  // Same orientation, so both molds are in the same casting frame.
  const double lean_to_full = testing::sampled_distance_mm(c.lean.mold_mm, c.sphere.full.mold_mm,
                                                           200000, 4 * kTargetDistanceMm);
  const double full_to_lean = testing::sampled_distance_mm(c.sphere.full.mold_mm, c.lean.mold_mm,
                                                           200000, 4 * kTargetDistanceMm);
  std::printf(
      "adaptive %zu of %zu faces; lean to full %.4f mm, full to lean %.4f mm (target %.2f)\n",
      c.lean.mold_mm.triangles.size(), c.sphere.full.mold_mm.triangles.size(), lean_to_full,
      full_to_lean, kTargetDistanceMm);
  EXPECT_LE(lean_to_full, kTargetDistanceMm);
  EXPECT_LE(full_to_lean, kTargetDistanceMm);
  EXPECT_NEAR(signed_volume_ml(c.lean.mold_mm), signed_volume_ml(c.sphere.full.mold_mm),
              0.005 * signed_volume_ml(c.sphere.full.mold_mm));
}

TEST(AdaptiveMoldMesh, StaysClosedManifoldAndComesApartInTheLayoutsPieces) {
  testing::expect_sound_lean_mold(adaptive_case());
}

// At the inner surface the bounded mold's slot is at least the cut gap less the contour's rounding
// and within the tolerance of the full mold's (the slot walls and rims keep every voxel).
TEST(AdaptiveMoldMesh, KeepsTheCutGapAtTheInnerSurface) {
  const testing::RemoldedSphere& c = adaptive_case();
  const std::vector<Eigen::Vector3d> stations = testing::equator_cut_stations();
  for (const Eigen::Vector3d& q : stations) {
    const double full = testing::equator_open_width_mm(c.sphere.full, q, 0.05),
                 lean = testing::equator_open_width_mm(c.lean, q, 0.05);
    EXPECT_GE(lean, c.options.cut_gap_mm - 0.06) << "at " << q.transpose();
    EXPECT_NEAR(lean, full, kTargetDistanceMm) << "at " << q.transpose();
  }
  EXPECT_GE(stations.size(), 9u);
}

// The detail mask is honoured: marked everywhere, the adaptive contour keeps (nearly) every
// voxel's triangles (OpenVDB's adaptive builder drops a few degenerate quads and places the points
// by its own rule: 0.069 / 0.044 mm from the uniform contour, measured); marked on the upper half,
// only the lower half gets large triangles.
TEST(AdaptiveMoldMesh, KeepsEveryVoxelWhereTheDetailMaskSaysSo) {
  const DistanceField field(testing::make_uv_sphere(6, 24, 48), 0.2, 0.8, 0.8);
  const DerivedField offset = [](const Eigen::Vector3d&, float phi) { return phi - 0.3f; };
  ContourOptions adaptive;
  adaptive.adaptivity = 0.05;
  const IndexedMesh full = field.contour_derived({}, offset);
  const IndexedMesh merged = field.contour_derived({}, offset, {}, nullptr, adaptive);
  adaptive.detail = [](const Eigen::Vector3d& p, float) { return p.z() > 0; };
  const IndexedMesh half = field.contour_derived({}, offset, {}, nullptr, adaptive);
  adaptive.detail = [](const Eigen::Vector3d&, float) { return true; };
  const IndexedMesh kept = field.contour_derived({}, offset, {}, nullptr, adaptive);
  const std::size_t n = full.triangles.size();
  EXPECT_GT(kept.triangles.size(), n * 9 / 10);
  EXPECT_LE(kept.triangles.size(), n);
  EXPECT_LT(merged.triangles.size(), n / 2);
  EXPECT_GT(half.triangles.size(), (n + merged.triangles.size()) / 2 * 8 / 10);
  EXPECT_LT(half.triangles.size(), n * 9 / 10);
  EXPECT_LE(testing::sampled_distance_mm(kept, full, 50000, 0.2), kMeasuredDistanceMm);
  EXPECT_LE(testing::sampled_distance_mm(full, kept, 50000, 0.2), kMeasuredDistanceMm);
  for (const IndexedMesh* m : {&merged, &half, &kept}) {
    const MeshCheckResult check = run_mesh_check(*m, MeshCheckOptions{});
    EXPECT_TRUE(check.watertight && check.manifold && check.outward);
  }
}

// A bounded contour of a 0.6 mm shell round a 6 mm sphere (voxel 0.2 mm): far fewer triangles
// than the uniform contour, within the bound of it both ways, closed and manifold.
TEST(AdaptiveMoldMesh, BoundedContourOfASphereStaysWithinTheBoundBothWays) {
  const DistanceField field(testing::make_uv_sphere(6, 24, 48), 0.2, 0.8, 0.8);
  const DerivedField shell = [](const Eigen::Vector3d&, float phi) {
    return std::max(phi - 0.3f, -phi - 0.3f);
  };
  ContourOptions bounded;
  bounded.max_error_mm = kTargetDistanceMm;
  const IndexedMesh full = field.contour_derived({}, shell);
  const IndexedMesh lean = field.contour_derived({}, shell, {}, nullptr, bounded);
  const double lean_to_full = testing::sampled_distance_mm(lean, full, 100000, 0.2);
  const double full_to_lean = testing::sampled_distance_mm(full, lean, 100000, 0.2);
  std::printf("bounded sphere: %zu of %zu faces; lean to full %.4f mm, full to lean %.4f mm\n",
              lean.triangles.size(), full.triangles.size(), lean_to_full, full_to_lean);
  EXPECT_LT(lean.triangles.size(), full.triangles.size() / 3);  // 3.2x measured (R 6 mm)
  EXPECT_LE(lean_to_full, kTargetDistanceMm);
  EXPECT_LE(full_to_lean, kTargetDistanceMm);
  const MeshCheckResult check = run_mesh_check(lean, MeshCheckOptions{});
  EXPECT_TRUE(check.watertight && check.manifold && check.outward);
  EXPECT_EQ(check.self_intersections, 0u);
}

TEST(AdaptiveMoldMesh, RejectsAnAdaptivityOutsideZeroToOne) {
  const DistanceField field(testing::make_cube(10.0), 0.5, 1.5, 1.5);
  const DerivedField base = [](const Eigen::Vector3d&, float phi) { return phi; };
  for (double a : {-0.1, 1.5}) {
    ContourOptions contour;
    contour.adaptivity = a;
    EXPECT_THROW(field.contour_derived({}, base, {}, nullptr, contour), UsageError) << a;
  }
}

}  // namespace
}  // namespace flexcast
