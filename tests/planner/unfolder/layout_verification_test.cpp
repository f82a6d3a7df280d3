// Verification on another discretisation (issue 17): a layout the Unfolder found feasible on a
// sphere verifies on an isotropic remesh as it is; the same layout with its one cut deleted by
// hand (as if the last removal had taken it) is caught, and restoring cuts brings the cut back.

#include "planner/unfolder/layout_verification.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "tests/planner/helpers/test_meshes.h"
#include "tests/planner/unfolder/unfold_layouts.h"

namespace flexcast {
namespace {

ExtractionOptions quick_pull() {
  ExtractionOptions o;
  o.max_steps = 400;
  return o;
}

struct UnfoldedSphere {
  IndexedMesh mesh = testing::make_icosphere(40, 2);
  std::vector<std::int32_t> patches = testing::direction_patches(mesh, 8);
  CutGraph graph = build_cut_graph(mesh, patches);
  UnfoldResult result;
  UnfoldedSphere() {
    const ExtractionCast cast(mesh);
    UnfoldOptions options;
    options.threads = 2;
    result =
        run_unfolder(mesh, patches, graph, simulation_evaluator(cast, mesh, quick_pull()), options);
  }
};

VerificationOptions at_6_mm() {
  VerificationOptions o;
  o.edge_mm = 6;
  o.threads = 2;
  return o;
}

TEST(LayoutVerification, AFeasibleSphereLayoutVerifiesAsItIsOnARemesh) {
  const UnfoldedSphere s;
  ASSERT_EQ(s.result.pieces, 1u);
  ASSERT_EQ(s.result.removals.size(), s.graph.polylines.size() - s.result.kept_polylines.size());
  const VerificationResult v =
      verify_on_remesh(s.mesh, s.patches, s.graph, s.result, quick_pull(), at_6_mm());
  ASSERT_TRUE(v.verified) << (v.notes.empty() ? "" : v.notes.back());
  EXPECT_GE(v.remesh_faces, 3 * s.mesh.triangles.size());  // 6 mm edges on a sphere of 12 mm ones
  ASSERT_EQ(v.piece_stretch.size(), 1u);
  EXPECT_GT(v.piece_stretch[0], 1.0);
  EXPECT_LE(v.max_stretch, at_6_mm().max_stretch);
  EXPECT_EQ(v.restored_cuts, 0u);
  EXPECT_EQ(v.layout.kept_polylines, s.result.kept_polylines);
  EXPECT_EQ(v.layout.piece_of_face, s.result.piece_of_face);
  EXPECT_EQ(v.layout.piece_max_stretch, s.result.piece_max_stretch);
}

TEST(LayoutVerification, CatchesALayoutWhoseCutWasDeletedAndRestoresIt) {
  const UnfoldedSphere s;
  ASSERT_EQ(s.result.pieces, 1u);
  // Delete the cuts by hand, as a last removal of the greedy loop would have: a closed shell.
  UnfoldResult closed = s.result;
  for (std::uint32_t k : s.result.kept_polylines)
    closed.removals.push_back(
        {k, false, {s.result.max_stretch, s.result.max_stretch}, {false, false}});
  closed.kept_polylines.clear();
  VerificationOptions no_restore = at_6_mm();
  no_restore.restore_cuts = false;
  const VerificationResult caught =
      verify_on_remesh(s.mesh, s.patches, s.graph, closed, quick_pull(), no_restore);
  ASSERT_TRUE(caught.verified);
  EXPECT_GT(caught.max_stretch, no_restore.max_stretch);  // it does not come off: the gate fails
  EXPECT_TRUE(caught.layout.kept_polylines.empty());

  const VerificationResult restored =
      verify_on_remesh(s.mesh, s.patches, s.graph, closed, quick_pull(), at_6_mm());
  ASSERT_TRUE(restored.verified);
  EXPECT_GE(restored.restored_cuts, 1u);
  EXPECT_LE(restored.max_stretch, at_6_mm().max_stretch);
  EXPECT_FALSE(restored.layout.kept_polylines.empty());
  for (std::uint32_t k : restored.layout.kept_polylines)  // only the deleted cuts came back
    EXPECT_TRUE(std::count(s.result.kept_polylines.begin(), s.result.kept_polylines.end(), k)) << k;
  EXPECT_FALSE(restored.notes.empty());
}

}  // namespace
}  // namespace flexcast
