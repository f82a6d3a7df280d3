// The procedural figurines the Unfolder is measured on (bench/planner/shapes): each is a closed,
// manifold, outward mesh of one piece, standing on z = 0, the same for the same seed, and the
// parameters do what they say (a bent arm comes back to within its gap of the body).
#include <gtest/gtest.h>

#include "bench/planner/shapes/figurine.h"
#include "planner/check/mesh_check.h"

namespace flexcast::shapes {
namespace {

MeshCheckResult check(const IndexedMesh& mesh) {
  MeshCheckOptions options;
  options.find_self_intersections = false;  // a level set's surface cannot cross itself
  return run_mesh_check(mesh, options);
}

TEST(Figurines, EverySeedGivesAClosedManifoldOutwardMeshOfOnePieceOnTheGround) {
  for (std::uint64_t seed : {1u, 2u, 3u, 4u, 5u}) {
    const FigurineParams params = random_figurine(seed);
    const IndexedMesh mesh = make_figurine(params, 1.0);
    const MeshCheckResult r = check(mesh);
    SCOPED_TRACE(describe(params));
    EXPECT_TRUE(r.manifold);
    EXPECT_TRUE(r.watertight);
    EXPECT_TRUE(r.outward);
    EXPECT_TRUE(r.consistently_oriented);
    EXPECT_EQ(r.components, 1u);
    EXPECT_NEAR(r.bbox_mm.min.z(), 0.0, 1.0);
    EXPECT_GT(r.bbox_mm.size().maxCoeff(), 80.0);  // in the castable range (seed: 5-18 cm)
    EXPECT_LT(r.bbox_mm.size().maxCoeff(), 140.0);
    EXPECT_GT(r.volume_ml, 20.0);
  }
}

TEST(Figurines, TheSameSeedGivesTheSameMeshAndAnotherSeedAnother) {
  const IndexedMesh a = make_figurine(random_figurine(7), 1.5);
  const IndexedMesh b = make_figurine(random_figurine(7), 1.5);
  ASSERT_EQ(a.positions.size(), b.positions.size());
  ASSERT_EQ(a.triangles, b.triangles);
  for (std::size_t i = 0; i < a.positions.size(); ++i) EXPECT_EQ(a.positions[i], b.positions[i]);
  EXPECT_NE(describe(random_figurine(7)), describe(random_figurine(8)));
}

TEST(Figurines, LimbsAddGenusWhenTheyTouchAndArmsComeBackToTheirGap) {
  FigurineParams arms;
  arms.quadruped = false;
  arms.arms = 2;
  arms.bend = 1.0;
  arms.gap_mm = 2.5;
  FigurineParams none = arms;
  none.arms = 0;
  const MeshCheckResult with = check(make_figurine(arms, 1.0));
  const MeshCheckResult without = check(make_figurine(none, 1.0));
  // Arms add volume, and bent back to a 2.5 mm gap they still do not fuse with the body (genus 0).
  EXPECT_GT(with.volume_ml, without.volume_ml + 2.0);
  ASSERT_TRUE(with.genus.has_value());
  EXPECT_EQ(*with.genus, 0);
  // With no gap at all, each arm closes a loop with the body: one handle per arm.
  arms.gap_mm = -2.0 * arms.limb_radius_mm;
  const MeshCheckResult fused = check(make_figurine(arms, 1.0));
  ASSERT_TRUE(fused.genus.has_value());
  EXPECT_EQ(*fused.genus, 2);
}

}  // namespace
}  // namespace flexcast::shapes
