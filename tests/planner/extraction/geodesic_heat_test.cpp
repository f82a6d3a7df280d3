// Heat-method geodesics: from a piece's border (the seed's moving forces) and from any vertices of
// a mesh with one factorised heat flow (the extraction search's extremities, issue 25).
#include "planner/extraction/geodesic_heat.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "planner/errors.h"
#include "planner/extraction/mold_piece.h"
#include "tests/planner/extraction/simulation_fixtures.h"

namespace flexcast {
namespace {

constexpr double kRadius = 50.0;

TEST(SimulationGeodesics, DistanceFromAVertexOfASphereFollowsTheGreatCircles) {
  const IndexedMesh sphere = testing::make_icosphere(kRadius, 4);
  const GeodesicHeatSolver solver(sphere);
  const std::uint32_t source = 0;
  const GeodesicHeatResult r = solver.distance_from_vertices({source});
  ASSERT_EQ(r.distance_mm.size(), sphere.positions.size());
  EXPECT_FALSE(r.has_border);
  EXPECT_EQ(r.distance_mm[source], 0.0);
  const Eigen::Vector3d s = sphere.positions[source].normalized();
  double worst = 0;
  for (std::size_t v = 0; v < sphere.positions.size(); ++v) {
    const double arc =
        kRadius * std::acos(std::clamp(s.dot(sphere.positions[v].normalized()), -1.0, 1.0));
    worst = std::max(worst, std::abs(r.distance_mm[v] - arc));
  }
  EXPECT_LT(worst, 0.05 * std::numbers::pi * kRadius);  // within 5 % of the half circumference
  // The farthest vertex is the antipode's neighbourhood.
  const auto far =
      std::max_element(r.distance_mm.begin(), r.distance_mm.end()) - r.distance_mm.begin();
  EXPECT_LT(s.dot(sphere.positions[static_cast<std::size_t>(far)].normalized()), -0.95);
}

TEST(SimulationGeodesics, OneSolverAnswersEveryQueryAsAFreshOneWould) {
  const IndexedMesh sphere = testing::make_icosphere(kRadius, 3);
  const MoldPiece cap = make_mold_piece(
      sphere, testing::faces_where(sphere, [](const Eigen::Vector3d& c) { return c.z() > -10; }));
  const GeodesicHeatSolver shared(cap.mesh);
  const GeodesicHeatResult first = shared.distance_from_vertices({3});
  const GeodesicHeatResult second = shared.distance_from_vertices({7, 11});
  EXPECT_EQ(second.distance_mm,
            GeodesicHeatSolver(cap.mesh).distance_from_vertices({7, 11}).distance_mm);
  EXPECT_EQ(first.distance_mm,
            GeodesicHeatSolver(cap.mesh).distance_from_vertices({3}).distance_mm);
  EXPECT_EQ(second.distance_mm[7], 0.0);
  EXPECT_EQ(second.distance_mm[11], 0.0);
  EXPECT_THROW(
      shared.distance_from_vertices({static_cast<std::uint32_t>(cap.mesh.positions.size())}),
      UsageError);
  for (double d : shared.distance_from_vertices({}).distance_mm) EXPECT_EQ(d, 0.0);
}

}  // namespace
}  // namespace flexcast
