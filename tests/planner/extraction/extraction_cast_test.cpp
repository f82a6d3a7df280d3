#include "planner/extraction/extraction_cast.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "tests/planner/helpers/test_meshes.h"

namespace flexcast {
namespace {

TEST(SimulationExtractionCast, SignedDistanceOfASphere) {
  const IndexedMesh sphere = testing::make_icosphere(50.0, 3);
  // The polygon lies between the sphere and the sphere shrunk by its largest sagitta; each face
  // is at most (radius − distance of its plane from the centre) inside: 0.23 mm here, where the
  // test allowed 0.8 mm before.
  double sagitta = 0;
  for (const auto& t : sphere.triangles) {
    const Eigen::Vector3d& a = sphere.positions[t[0]];
    const Eigen::Vector3d n =
        (sphere.positions[t[1]] - a).cross(sphere.positions[t[2]] - a).normalized();
    sagitta = std::max(sagitta, 50.0 - std::abs(n.dot(a)));
  }
  ASSERT_LT(sagitta, 0.25);
  const ExtractionCast cast(sphere);
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(10, 20, 5),
                                   Eigen::Vector3d(70, 0, 0), Eigen::Vector3d(-30, 60, 40)}) {
    const double exact = p.norm() - 50.0;
    EXPECT_NEAR(cast.closest_point(p).signed_distance_mm, exact, sagitta + 1e-9) << p.transpose();
    EXPECT_NEAR(cast.grid_signed_distance_mm(p), exact, cast.grid_cell_mm()) << p.transpose();
  }
  const CastSurfacePoint c = cast.closest_point(Eigen::Vector3d(0, 0, 80));
  EXPECT_GT(c.normal.z(), 0.99);
  EXPECT_NEAR(c.point.norm(), 50.0, sagitta + 1e-9);
  EXPECT_GT(cast.grid_distance_gradient(Eigen::Vector3d(60, 0, 0)).x(), 0.9);
}

TEST(SimulationExtractionCast, SurfacePointsHaveZeroDistanceAndOutwardNormals) {
  const IndexedMesh cube = testing::make_cube(10.0);
  const ExtractionCast cast(cube);
  for (const Eigen::Vector3d& p : cube.positions) {
    const CastSurfacePoint c = cast.closest_point(p);
    EXPECT_NEAR(c.signed_distance_mm, 0, 1e-9);
    EXPECT_GT(c.normal.dot(p - Eigen::Vector3d(5, 5, 5)), 0);
  }
  EXPECT_LT(cast.closest_point(Eigen::Vector3d(5, 5, 9)).signed_distance_mm, 0);
}

TEST(SimulationExtractionCast, OrientedBoxFitsARotatedBox) {
  IndexedMesh box = testing::make_cube(1.0);
  const Eigen::Matrix3d r = Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  for (Eigen::Vector3d& p : box.positions)
    p = r * Eigen::Vector3d(p.x() * 40, p.y() * 20, p.z() * 10);
  const OrientedBox obb = oriented_bounding_box(box);
  EXPECT_NEAR(obb.half_extent_mm.prod() * 8, 40 * 20 * 10, 1e-6);
  for (const Eigen::Vector3d& p : box.positions)
    EXPECT_TRUE(obb.contains(p + (obb.centre - p) * 1e-9));
  EXPECT_TRUE(obb.intersects_triangle(obb.centre, obb.centre + Eigen::Vector3d(100, 0, 0),
                                      obb.centre + Eigen::Vector3d(0, 100, 0)));
  EXPECT_FALSE(obb.intersects_triangle(Eigen::Vector3d(0, 0, 50), Eigen::Vector3d(1, 0, 50),
                                       Eigen::Vector3d(0, 1, 50)));
}

}  // namespace
}  // namespace flexcast
