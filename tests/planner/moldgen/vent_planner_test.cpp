#include "planner/moldgen/vent_planner.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "planner/errors.h"
#include "planner/moldgen/distance_field.h"
#include "tests/planner/helpers/test_meshes.h"
#include "tests/planner/moldgen/mold_test_support.h"

namespace flexcast {
namespace {

TEST(MoldVentPlanner, SphericalFibonacciPointsAreUnitAndEvenlySpread) {
  const auto points = spherical_fibonacci(1000);
  ASSERT_EQ(points.size(), 1000u);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  int upper = 0;
  for (const Eigen::Vector3d& p : points) {
    EXPECT_NEAR(p.norm(), 1.0, 1e-12);
    mean += p / 1000.0;
    upper += p.z() > 0;
  }
  EXPECT_LT(mean.norm(), 0.01);
  EXPECT_EQ(upper, 500);
  // No direction of the sphere is farther than ~4.5 degrees from a sample.
  double worst = 1;
  for (const Eigen::Vector3d& q : spherical_fibonacci(3000)) {
    double best = -1;
    for (const Eigen::Vector3d& p : points) best = std::max(best, p.dot(q));
    worst = std::min(worst, best);
  }
  EXPECT_GT(worst, std::cos(4.5 * M_PI / 180));
}

TEST(MoldVentPlanner, ConvexShapeNeedsOnlyThePourHole) {
  const IndexedMesh sphere = testing::make_icosphere(20, 3);
  const VentPlan plan = plan_vents(sphere);
  EXPECT_EQ(plan.fewest_maxima, 1u);
  EXPECT_TRUE(plan.vent_vertices.empty());
  EXPECT_GT(plan.up.z(), 0.9) << "ties go to the preferred up";
  EXPECT_EQ(plan.uncovered_vertices, 0u);
}

TEST(MoldVentPlanner, DownwardCapIsNotAnAirTrap) {
  // A ball with a dimple pushed up into its bottom: the dimple's apex is a local maximum of
  // height, but the surface there faces down (the cavity lies above it), so no air collects.
  IndexedMesh ball = testing::make_icosphere(10, 3);
  for (Eigen::Vector3d& p : ball.positions) {
    const double rho = std::hypot(p.x(), p.y());
    if (p.z() < 0 && rho < 5) p.z() += 4 * std::pow(1 - (rho / 5) * (rho / 5), 2);
  }
  // Counted without normals, the ball has two maxima of height: the top and the dimple's apex.
  std::vector<double> highest_neighbour(ball.positions.size(), -1e300);
  for (const auto& t : ball.triangles)
    for (int k = 0; k < 3; ++k)
      for (int j = 1; j < 3; ++j)
        highest_neighbour[t[k]] =
            std::max(highest_neighbour[t[k]], ball.positions[t[(k + j) % 3]].z());
  std::vector<std::uint32_t> height_maxima;
  for (std::uint32_t v = 0; v < ball.positions.size(); ++v)
    if (ball.positions[v].z() > highest_neighbour[v]) height_maxima.push_back(v);
  ASSERT_EQ(height_maxima.size(), 2u) << "the dimple must make a second maximum of height";
  const auto traps = air_trapping_maxima(ball, {0, 0, 1});
  ASSERT_EQ(traps.size(), 1u) << "the downward-facing apex of the dimple is not an air trap";
  EXPECT_GT(ball.positions[traps[0]].z(), 9.9);
}

TEST(MoldVentPlanner, ShakingMergesNearbyMaximaAndGreedyCoverTakesEveryVertex) {
  // Arms rising away from the centre trap air at their tips; shaking harder never needs more vents.
  const IndexedMesh urchin =
      DistanceField(testing::make_sea_urchin(18, 5), 0.8, 2.4, 2.4).zero_surface();
  VentPlanOptions still, shaken;
  still.forced_up = shaken.forced_up = Eigen::Vector3d(0.2, 0.3, 1.0);
  still.shaking_angle_deg = 0;
  shaken.shaking_angle_deg = 30;
  const VentPlan a = plan_vents(urchin, still), b = plan_vents(urchin, shaken);
  EXPECT_GE(a.vent_vertices.size(), b.vent_vertices.size());
  EXPECT_GE(a.vent_vertices.size(), 1u);
  for (const VentPlan* plan : {&a, &b}) {
    std::vector<std::uint32_t> chosen{plan->pour_vertex};
    chosen.insert(chosen.end(), plan->vent_vertices.begin(), plan->vent_vertices.end());
    for (const auto& reach : plan->reachable) {
      if (reach.empty()) continue;
      bool covered = false;
      for (std::uint32_t m : reach)
        covered |= std::find(chosen.begin(), chosen.end(), plan->maxima[m]) != chosen.end();
      EXPECT_TRUE(covered);
    }
  }
}

TEST(MoldVentPlanner, RejectsBadOptions) {
  const IndexedMesh sphere = testing::make_icosphere(10, 1);
  VentPlanOptions o;
  o.shaking_angle_deg = -1;
  EXPECT_THROW(plan_vents(sphere, o), UsageError);
  o.shaking_angle_deg = 10;
  o.directions = 0;
  EXPECT_THROW(plan_vents(sphere, o), UsageError);
}

}  // namespace
}  // namespace flexcast
