#include "planner/extraction/extraction_simulation.h"

#include <gtest/gtest.h>

#include <tbb/task_arena.h>
#include <cmath>
#include <numbers>

#include "planner/errors.h"
#include "planner/extraction/mold_piece.h"
#include "tests/planner/extraction/simulation_fixtures.h"

namespace flexcast {
namespace {

using testing::all_faces;
using testing::faces_where;
using testing::make_icosphere;
using testing::meridian_cut;

constexpr double kRadius = 50.0;

const IndexedMesh& sphere_mesh() {
  static const IndexedMesh mesh = make_icosphere(kRadius, 3);
  return mesh;
}

const ExtractionCast& sphere_cast() {
  static const ExtractionCast cast(sphere_mesh());
  return cast;
}

// Three quarters of the sphere (down to z = −r/2): its rim (radius 0.87 r) must pass the equator.
std::vector<std::uint32_t> deep_cup_faces() {
  return faces_where(sphere_mesh(),
                     [](const Eigen::Vector3d& c) { return c.z() > -0.5 * kRadius; });
}

// One short slit from the cup's rim up to z = r/2, along a meridian.
std::vector<MeshEdge> rim_slit() {
  std::vector<MeshEdge> cut;
  for (const MeshEdge& e : meridian_cut(sphere_mesh()))
    if (sphere_mesh().positions[e[0]].z() < 0.5 * kRadius &&
        sphere_mesh().positions[e[1]].z() < 0.5 * kRadius)
      cut.push_back(e);
  return cut;
}

TEST(SimulationExtraction, HemisphereCapComesOffWithNearlyNoStretch) {
  const MoldPiece cap =
      make_mold_piece(sphere_mesh(), faces_where(sphere_mesh(), [](auto c) { return c.z() > 0; }));
  const ExtractionResult r = simulate_extraction(sphere_cast(), cap.mesh);
  EXPECT_EQ(r.status, ExtractionStatus::kExtracted);
  EXPECT_LT(r.max_principal_stretch, 1.02);
  ASSERT_EQ(r.face_max_stretch.size(), cap.mesh.triangles.size());
  for (double s : r.face_max_stretch) EXPECT_GE(s, 1.0 - 1e-9);
}

TEST(SimulationExtraction, UncutDeepCupMustStretchItsRimOverTheEquator) {
  // The rim, of radius r·cos(30°), has to grow to r: a stretch of at least 1/cos(30°) ≈ 1.155.
  const MoldPiece cup = make_mold_piece(sphere_mesh(), deep_cup_faces());
  const ExtractionResult r = simulate_extraction(sphere_cast(), cup.mesh);
  EXPECT_EQ(r.status, ExtractionStatus::kExtracted);
  // At least the stated bound (1% below it for the polygonal rim), and no more than a cup whose
  // rim passes the equator needs (a wrong pull or a stuck vertex overstretches).
  EXPECT_GT(r.max_principal_stretch, 0.99 / std::cos(30 * std::numbers::pi / 180));
  EXPECT_LT(r.max_principal_stretch, 1.3);
}

TEST(SimulationExtraction, SphereLikeCupOpenedByOneShortCutComesOffWithLowStretch) {
  const std::vector<MeshEdge> slit = rim_slit();
  ASSERT_GE(slit.size(), 3u);
  const MoldPiece cup = make_mold_piece(sphere_mesh(), deep_cup_faces(), slit);
  const ExtractionResult cut = simulate_extraction(sphere_cast(), cup.mesh);
  const ExtractionResult uncut =
      simulate_extraction(sphere_cast(), make_mold_piece(sphere_mesh(), deep_cup_faces()).mesh);
  EXPECT_EQ(cut.status, ExtractionStatus::kExtracted);
  EXPECT_LT(cut.max_principal_stretch, 1.11);
  EXPECT_LT(cut.max_principal_stretch, uncut.max_principal_stretch - 0.03);
}

TEST(SimulationExtraction, ClosedSphereWithoutCutDoesNotComeOff) {
  const MoldPiece piece = make_mold_piece(sphere_mesh(), all_faces(sphere_mesh()));
  ExtractionOptions options;
  options.max_steps = 150;
  const ExtractionResult r = simulate_extraction(sphere_cast(), piece.mesh, options);
  EXPECT_EQ(r.status, ExtractionStatus::kInfeasible);
  EXPECT_EQ(r.steps, 150);
}

TEST(SimulationExtraction, StepLimitIsHonoured) {
  const MoldPiece cup = make_mold_piece(sphere_mesh(), deep_cup_faces());
  ExtractionOptions options;
  options.max_steps = 7;
  const ExtractionResult r = simulate_extraction(sphere_cast(), cup.mesh, options);
  EXPECT_EQ(r.status, ExtractionStatus::kInfeasible);
  EXPECT_EQ(r.steps, 7);
}

TEST(SimulationExtraction, EarlyAbortStopsAsSoonAsTheStretchPassesTheThreshold) {
  const MoldPiece cup = make_mold_piece(sphere_mesh(), deep_cup_faces());
  const ExtractionResult full = simulate_extraction(sphere_cast(), cup.mesh);
  ExtractionOptions options;
  options.abort_stretch = 1.05;
  const ExtractionResult r = simulate_extraction(sphere_cast(), cup.mesh, options);
  EXPECT_EQ(r.status, ExtractionStatus::kAborted);
  EXPECT_GT(r.max_principal_stretch, 1.05);
  EXPECT_LT(r.steps, full.steps);
}

TEST(SimulationExtraction, IsDeterministic) {
  const MoldPiece cup = make_mold_piece(sphere_mesh(), deep_cup_faces(), rim_slit());
  const ExtractionResult a = simulate_extraction(sphere_cast(), cup.mesh);
  const ExtractionResult b = simulate_extraction(sphere_cast(), cup.mesh);
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_EQ(a.max_principal_stretch, b.max_principal_stretch);
  EXPECT_EQ(a.face_max_stretch, b.face_max_stretch);
}

TEST(SimulationExtraction, LargePieceGivesTheSameResultOnOneThreadAsOnTwo) {
  // Refined well past 1,024 triangles, the piece's per-triangle and per-vertex work runs on TBB.
  const MoldPiece cup = make_mold_piece(sphere_mesh(), deep_cup_faces(), rim_slit());
  ExtractionOptions options;
  options.target_edge_mm = 2.5;
  options.max_steps = 60;
  ExtractionResult one, two;
  tbb::task_arena(1).execute([&] { one = simulate_extraction(sphere_cast(), cup.mesh, options); });
  tbb::task_arena(2).execute([&] { two = simulate_extraction(sphere_cast(), cup.mesh, options); });
  ASSERT_GT(one.simulation_mesh.triangles.size(), 2 * 4096u);
  EXPECT_EQ(one.steps, two.steps);
  EXPECT_EQ(one.max_principal_stretch, two.max_principal_stretch);
  EXPECT_EQ(one.simulation_face_max_stretch, two.simulation_face_max_stretch);
  EXPECT_GT(one.max_principal_stretch, 1.0);
}

TEST(SimulationExtraction, RemeshedPieceMapsStretchBackToInputFaces) {
  const MoldPiece cap =
      make_mold_piece(sphere_mesh(), faces_where(sphere_mesh(), [](auto c) { return c.z() > 0; }));
  ExtractionOptions options;
  options.target_edge_mm = 3.0;
  options.record_frames_every = 10;
  const ExtractionResult r = simulate_extraction(sphere_cast(), cap.mesh, options);
  EXPECT_EQ(r.status, ExtractionStatus::kExtracted);
  EXPECT_GT(r.simulation_mesh.triangles.size(), 2 * cap.mesh.triangles.size());
  ASSERT_EQ(r.face_max_stretch.size(), cap.mesh.triangles.size());
  double worst = 1;
  for (double s : r.face_max_stretch) worst = std::max(worst, s);
  EXPECT_DOUBLE_EQ(worst, r.max_principal_stretch);
  EXPECT_FALSE(r.frames.empty());
  EXPECT_EQ(r.frame_steps.back(), r.steps);
}

TEST(SimulationExtraction, RejectsBadOptionsAndEmptyPieces) {
  ExtractionOptions bad;
  bad.max_steps = 0;
  const MoldPiece cap =
      make_mold_piece(sphere_mesh(), faces_where(sphere_mesh(), [](auto c) { return c.z() > 0; }));
  EXPECT_THROW(simulate_extraction(sphere_cast(), cap.mesh, bad), UsageError);
  EXPECT_THROW(simulate_extraction(sphere_cast(), IndexedMesh{}), InvalidMesh);
}

// --- the extraction search (issue 25) ----------------------------------------------------------

// The search only runs when the seed's pull stalls: a piece it frees, or stretches past the abort,
// gives exactly the seed's result, recorded as freed from the border.
TEST(SimulationExtractionSearch, APieceTheSeedsPullFreesGivesTheSameResultFromTheBorder) {
  const MoldPiece cap = make_mold_piece(sphere_mesh(), deep_cup_faces(), rim_slit());
  ExtractionOptions seed;
  seed.max_steps = 300;
  ExtractionOptions search = seed;
  search.extremity_starts = 3;
  const ExtractionResult a = simulate_extraction(sphere_cast(), cap.mesh, seed);
  const ExtractionResult b = simulate_extraction(sphere_cast(), cap.mesh, search);
  ASSERT_TRUE(a.extracted());
  EXPECT_EQ(b.status, a.status);
  EXPECT_EQ(b.steps, a.steps);
  EXPECT_EQ(b.max_principal_stretch, a.max_principal_stretch);
  EXPECT_EQ(b.face_max_stretch, a.face_max_stretch);
  EXPECT_EQ(b.start, 0);
  EXPECT_EQ(b.starts_tried, 1);
  EXPECT_EQ(extraction_start_name(b.start), "border");
  // Aborted past the stretch asked for: not stalled, so not searched either.
  seed.abort_stretch = search.abort_stretch = 1.01;
  const ExtractionResult c = simulate_extraction(sphere_cast(), cap.mesh, seed);
  const ExtractionResult d = simulate_extraction(sphere_cast(), cap.mesh, search);
  ASSERT_EQ(c.status, ExtractionStatus::kAborted);
  EXPECT_EQ(d.status, c.status);
  EXPECT_EQ(d.steps, c.steps);
  EXPECT_EQ(d.starts_tried, 1);
}

TEST(SimulationExtractionSearch, AClosedPieceHasNoExtremityToStartFrom) {
  const MoldPiece closed = make_mold_piece(sphere_mesh(), all_faces(sphere_mesh()));
  ExtractionOptions search;
  search.max_steps = 50;
  search.extremity_starts = 3;
  const ExtractionResult r = simulate_extraction(sphere_cast(), closed.mesh, search);
  EXPECT_EQ(r.status, ExtractionStatus::kInfeasible);
  EXPECT_EQ(r.starts_tried, 1);
  EXPECT_EQ(r.start, 0);
}

TEST(SimulationExtractionSearch, RejectsANegativeNumberOfStarts) {
  const MoldPiece cap =
      make_mold_piece(sphere_mesh(), faces_where(sphere_mesh(), [](auto c) { return c.z() > 0; }));
  ExtractionOptions o;
  o.extremity_starts = -1;
  EXPECT_THROW(simulate_extraction(sphere_cast(), cap.mesh, o), UsageError);
  EXPECT_EQ(extraction_start_name(2), "extremity 2");
}

// A pull that has come to rest on the cast ends there, as infeasible, long before the step limit;
// one that comes off is not touched.
TEST(SimulationExtractionSearch, APullAtRestOnTheCastEndsEarlyAndAFreePullIsUntouched) {
  const MoldPiece closed = make_mold_piece(sphere_mesh(), all_faces(sphere_mesh()));
  ExtractionOptions o;
  o.max_steps = 400;
  const ExtractionResult full = simulate_extraction(sphere_cast(), closed.mesh, o);
  o.stop_at_rest = true;
  const ExtractionResult rest = simulate_extraction(sphere_cast(), closed.mesh, o);
  EXPECT_EQ(full.steps, 400);
  EXPECT_EQ(rest.status, ExtractionStatus::kInfeasible);
  EXPECT_LT(rest.steps, 200);
  const MoldPiece cap = make_mold_piece(sphere_mesh(), deep_cup_faces(), rim_slit());
  o.stop_at_rest = false;
  const ExtractionResult a = simulate_extraction(sphere_cast(), cap.mesh, o);
  o.stop_at_rest = true;
  const ExtractionResult b = simulate_extraction(sphere_cast(), cap.mesh, o);
  ASSERT_TRUE(a.extracted());
  EXPECT_EQ(b.status, a.status);
  EXPECT_EQ(b.steps, a.steps);
  EXPECT_EQ(b.face_max_stretch, a.face_max_stretch);
}

}  // namespace
}  // namespace flexcast
