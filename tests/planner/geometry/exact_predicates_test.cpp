// The orientation predicates give the true sign where floating point cannot.

#include "planner/geometry/exact_predicates.h"

#include <gtest/gtest.h>

#include <cmath>

#include "planner/geometry/triangle_intersection.h"

namespace flexcast {
namespace {

TEST(ExactPredicates, SignConvention) {
  const Eigen::Vector3d a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  EXPECT_EQ(orient3d(a, b, c, {0, 0, 1}), 1);
  EXPECT_EQ(orient3d(a, b, c, {0, 0, -1}), -1);
  EXPECT_EQ(orient3d(a, b, c, {5, 7, 0}), 0);
  EXPECT_EQ(orient2d(a, b, c, 2), 1);
}

TEST(ExactPredicates, OneUlpOffThePlaneIsSeen) {
  // Plane x + y + z = 1 through the unit points; its normal (b-a)x(c-a) is (1, 1, 1). The double
  // determinant of a point one ulp off the plane is below the rounding bound, so the exact path
  // decides.
  const Eigen::Vector3d a(1, 0, 0), b(0, 1, 0), c(0, 0, 1);
  EXPECT_EQ(orient3d(a, b, c, {0.5, 0.25, 0.25}), 0);
  EXPECT_EQ(orient3d(a, b, c, {0.5, 0.25, std::nextafter(0.25, 1.0)}), 1);
  EXPECT_EQ(orient3d(a, b, c, {0.5, 0.25, std::nextafter(0.25, 0.0)}), -1);
}

TEST(ExactPredicates, NearlyCoplanarSignsAreConsistentUnderPermutation) {
  // d = a + s (b - a) + t (c - a) rounded: within an ulp of the plane, where a plain double
  // evaluation gives different signs for different orders of the same four points.
  const Eigen::Vector3d a(0.1, 0.2, 0.7), b(0.3, 0.3, 0.4), c(0.7, 0.1, 0.2);
  for (int i = 0; i < 1000; ++i) {
    const double s = 0.001 * i, t = 0.37 - 0.0003 * i;
    const Eigen::Vector3d d = a + s * (b - a) + t * (c - a);
    const int reference = orient3d(a, b, c, d);
    EXPECT_EQ(orient3d(b, c, a, d), reference);
    EXPECT_EQ(orient3d(c, a, b, d), reference);
    EXPECT_EQ(orient3d(b, a, c, d), -reference);
    EXPECT_EQ(orient3d(a, c, b, d), -reference);
    EXPECT_EQ(orient3d(d, a, b, c), -reference);  // odd permutation of the four points
  }
}

TEST(ExactPredicates, CollinearIsExact) {
  const Eigen::Vector3d a(0, 0, 0), b(1e-3, 2e-3, 3e-3);
  EXPECT_TRUE(collinear(a, b, 4.0 * b));
  EXPECT_FALSE(collinear(a, b, Eigen::Vector3d(4e-3, 8e-3, std::nextafter(12e-3, 1.0))));
}

TEST(TriangleIntersection, TouchingCountsAndSeparatedDoesNot) {
  const TriangleCorners t = {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0),
                             Eigen::Vector3d(0, 1, 0)};
  // A vertical triangle whose lowest corner touches t's interior.
  EXPECT_TRUE(triangles_meet(t, {Eigen::Vector3d(0.2, 0.2, 0), Eigen::Vector3d(0.2, 0.2, 1),
                                 Eigen::Vector3d(0.3, 0.2, 1)}));
  EXPECT_FALSE(triangles_meet(t, {Eigen::Vector3d(0.2, 0.2, 1e-9), Eigen::Vector3d(0.2, 0.2, 1),
                                  Eigen::Vector3d(0.3, 0.2, 1)}));
  // Coplanar overlap, and coplanar disjoint.
  EXPECT_TRUE(triangles_meet(
      t, {Eigen::Vector3d(0.1, 0.1, 0), Eigen::Vector3d(2, 0.1, 0), Eigen::Vector3d(0.1, 2, 0)}));
  EXPECT_FALSE(triangles_meet(
      t, {Eigen::Vector3d(2, 2, 0), Eigen::Vector3d(3, 2, 0), Eigen::Vector3d(2, 3, 0)}));
  // Piercing.
  EXPECT_TRUE(triangles_meet(t, {Eigen::Vector3d(0.2, 0.2, -1), Eigen::Vector3d(0.2, 0.2, 1),
                                 Eigen::Vector3d(0.25, 0.3, 1)}));
}

TEST(TriangleIntersection, NeighboursOverlapOnlyWhenFolded) {
  const Eigen::Vector3d s0(0, 0, 0), s1(1, 0, 0);
  EXPECT_FALSE(edge_neighbours_overlap(s0, s1, {0.5, 1, 0}, {0.5, -1, 0}));  // flat, unfolded
  EXPECT_TRUE(
      edge_neighbours_overlap(s0, s1, {0.5, 1, 0}, {0.2, 0.5, 0}));  // folded onto each other
  EXPECT_FALSE(edge_neighbours_overlap(s0, s1, {0.5, 1, 0}, {0.5, 1, 1}));  // a dihedral angle
  const Eigen::Vector3d v(0, 0, 0);
  EXPECT_FALSE(vertex_neighbours_meet(v, {1, 0, 0}, {1, 1, 0}, {-1, 0, 0}, {-1, -1, 0}));
  EXPECT_TRUE(vertex_neighbours_meet(v, {1, 0, 0}, {1, 1, 0}, {1, 0.5, -1}, {1, 0.5, 1}));
}

}  // namespace
}  // namespace flexcast
