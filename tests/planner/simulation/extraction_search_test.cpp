// The extraction search (issue 25): peels from a piece's geodesic extremities when the seed's
// pull does not free it, and the geodesics from chosen vertices they are built on.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "errors.h"
#include "simulation/extraction_simulation.h"
#include "simulation/geodesic_heat.h"
#include "simulation/mold_piece.h"
#include "simulation_fixtures.h"

namespace flexcast {
namespace {

using testing::faces_where;
using testing::make_icosphere;

constexpr double kRadius = 50.0;

const IndexedMesh& sphere_mesh() {
  static const IndexedMesh mesh = make_icosphere(kRadius, 3);
  return mesh;
}

const ExtractionCast& sphere_cast() {
  static const ExtractionCast cast(sphere_mesh());
  return cast;
}

// Three quarters of the sphere, uncut: its rim must stretch by 1/cos(30°) ≈ 1.155 to pass the
// equator, whatever the movement.
std::vector<std::uint32_t> deep_cup_faces() {
  return faces_where(sphere_mesh(), [](const Eigen::Vector3d& c) { return c.z() > -0.5 * kRadius; });
}

TEST(SimulationGeodesicHeat, DistanceFromAPoleIsTheGreatCircleArc) {
  const IndexedMesh& mesh = sphere_mesh();
  std::uint32_t pole = 0;
  for (std::uint32_t v = 0; v < mesh.positions.size(); ++v)
    if (mesh.positions[v].z() > mesh.positions[pole].z()) pole = v;
  const GeodesicHeatResult g = geodesic_distance_from_vertices(mesh, {pole});
  EXPECT_EQ(g.distance_mm[pole], 0.0);
  double worst = 0;
  for (std::uint32_t v = 0; v < mesh.positions.size(); ++v) {
    const double arc = kRadius * std::acos(std::clamp(mesh.positions[v].z() / kRadius, -1.0, 1.0));
    worst = std::max(worst, std::abs(g.distance_mm[v] - arc));
  }
  // The heat method on 642 vertices: within a few per cent of the half circumference (157 mm).
  EXPECT_LT(worst, 0.05 * std::numbers::pi * kRadius);
  EXPECT_THROW(geodesic_distance_from_vertices(mesh, {static_cast<std::uint32_t>(mesh.positions.size())}),
               UsageError);
}

TEST(SimulationExtractionSearch, APieceTheSeedsPullFreesRunsNoPeel) {
  const MoldPiece cap = make_mold_piece(sphere_mesh(), faces_where(sphere_mesh(), [](auto c) { return c.z() > 0; }));
  ExtractionOptions options;
  options.extremity_starts = 3;
  const ExtractionResult r = simulate_extraction(sphere_cast(), cap.mesh, options);
  EXPECT_EQ(r.status, ExtractionStatus::kExtracted);
  EXPECT_EQ(r.start, 0);
  EXPECT_EQ(r.starts_tried, 1);
}

TEST(SimulationExtractionSearch, WhenNoStartFreesThePieceEveryPeelIsTriedAndTheSeedsPullIsReported) {
  const MoldPiece cup = make_mold_piece(sphere_mesh(), deep_cup_faces());
  ExtractionOptions seed;
  seed.abort_stretch = 1.12;  // below what any movement needs
  seed.max_steps = 200;
  const ExtractionResult pulled = simulate_extraction(sphere_cast(), cup.mesh, seed);
  ExtractionOptions search = seed;
  search.extremity_starts = 3;
  const ExtractionResult r = simulate_extraction(sphere_cast(), cup.mesh, search);
  EXPECT_EQ(pulled.status, ExtractionStatus::kAborted);
  EXPECT_EQ(r.status, ExtractionStatus::kAborted);
  EXPECT_EQ(r.start, 0);  // no peel freed it: the result is the seed's pull, as without the search
  EXPECT_EQ(r.max_principal_stretch, pulled.max_principal_stretch);
  EXPECT_EQ(r.steps, pulled.steps);
  EXPECT_EQ(r.starts_tried, 4);  // the seed's pull and three peels (the cup has far more than three rim points)
  EXPECT_EQ(r.simulation_mesh.triangles.size(), pulled.simulation_mesh.triangles.size());
}

}  // namespace
}  // namespace flexcast
