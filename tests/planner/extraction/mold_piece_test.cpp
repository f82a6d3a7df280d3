#include "planner/extraction/mold_piece.h"

#include <gtest/gtest.h>

#include "planner/errors.h"
#include "planner/extraction/geodesic_heat.h"
#include "planner/extraction/piece_remesh.h"
#include "tests/planner/extraction/simulation_fixtures.h"

namespace flexcast {
namespace {

TEST(SimulationMoldPiece, CutSplitsTheVerticesInsideIt) {
  const IndexedMesh sphere = testing::make_icosphere(1.0, 2);
  const std::vector<MeshEdge> cut = testing::meridian_cut(sphere, 0.5);
  ASSERT_GE(cut.size(), 2u);
  const MoldPiece closed = make_mold_piece(sphere, testing::all_faces(sphere));
  const MoldPiece open = make_mold_piece(sphere, testing::all_faces(sphere), cut);
  EXPECT_EQ(closed.mesh.positions.size(), sphere.positions.size());
  // An open slit of k edges duplicates its k − 1 inner vertices.
  EXPECT_EQ(open.mesh.positions.size(), sphere.positions.size() + cut.size() - 1);
  for (std::size_t v = 0; v < open.mesh.positions.size(); ++v)
    EXPECT_EQ(open.mesh.positions[v], sphere.positions[open.source_vertex[v]]);
  EXPECT_THROW(make_mold_piece(sphere, {static_cast<std::uint32_t>(sphere.triangles.size())}),
               UsageError);
}

TEST(SimulationPieceRemesh, RefinesToTheTargetAndKeepsAreaAndSources) {
  const IndexedMesh cap = testing::make_hemisphere(10.0, 1);
  const PieceRemeshResult r = remesh_piece(cap, {.target_edge_mm = 1.0});
  auto area = [](const IndexedMesh& m, std::size_t f) {
    const Triangle& t = m.triangles[f];
    return 0.5 * (m.positions[t[1]] - m.positions[t[0]])
                     .cross(m.positions[t[2]] - m.positions[t[0]])
                     .norm();
  };
  std::vector<double> child_area(cap.triangles.size(), 0.0);
  for (std::size_t f = 0; f < r.mesh.triangles.size(); ++f) {
    const Triangle& t = r.mesh.triangles[f];
    for (int k = 0; k < 3; ++k)
      EXPECT_LE((r.mesh.positions[t[k]] - r.mesh.positions[t[(k + 1) % 3]]).norm(),
                4.0 / 3.0 + 1e-9);
    child_area[r.source_face[f]] += area(r.mesh, f);
  }
  for (std::size_t f = 0; f < cap.triangles.size(); ++f)
    EXPECT_NEAR(child_area[f], area(cap, f), 1e-9);
}

TEST(SimulationGeodesicHeat, DistanceFromTheRimOfAHemisphere) {
  const IndexedMesh cap = testing::make_hemisphere(1.0, 4);
  const GeodesicHeatResult g = geodesic_distance_from_border(cap);
  ASSERT_TRUE(g.has_border);
  double worst = 0;
  for (std::size_t v = 0; v < cap.positions.size(); ++v) {
    // Exact: the arc from the equator, r·asin(z/r).
    const double exact = std::asin(std::clamp(cap.positions[v].z(), -1.0, 1.0));
    worst = std::max(worst, std::abs(g.distance_mm[v] - exact));
  }
  EXPECT_LT(worst, 0.05);
  EXPECT_FALSE(geodesic_distance_from_border(testing::make_icosphere(1.0, 1)).has_border);
}

}  // namespace
}  // namespace flexcast
