// The greedy cut optimiser: its bookkeeping with a deterministic geometric score (fast), and the
// seed's behaviour with the real extraction simulation on a sphere and a torus.

#include "planner/unfolder/unfolder.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <map>
#include <numeric>

#include "planner/extraction/mold_piece.h"
#include "tests/planner/helpers/test_meshes.h"
#include "tests/planner/unfolder/unfold_layouts.h"

namespace flexcast {
namespace {

/// A stand-in score with the shape of the real one: a piece gets harder to remove the more area
/// it has per length of border and cut. Closed pieces (no border) never come off.
PieceEvaluator geometric_evaluator(const IndexedMesh& mesh) {
  return [&mesh](const std::vector<std::uint32_t>& faces, const std::vector<MeshEdge>& cuts,
                 double abort) {
    const MoldPiece piece = make_mold_piece(mesh, faces, cuts);
    std::map<std::pair<std::uint32_t, std::uint32_t>, int> uses;
    double area = 0;
    for (const Triangle& t : piece.mesh.triangles) {
      const auto& P = piece.mesh.positions;
      area += 0.5 * (P[t[1]] - P[t[0]]).cross(P[t[2]] - P[t[0]]).norm();
      for (int k = 0; k < 3; ++k) ++uses[std::minmax(t[k], t[(k + 1) % 3])];
    }
    double border = 0;
    for (const auto& [e, n] : uses)
      if (n == 1) border += (piece.mesh.positions[e.first] - piece.mesh.positions[e.second]).norm();
    PieceEvaluation result;
    if (border == 0) return PieceEvaluation{ExtractionStatus::kInfeasible, 1e9, {}};
    result.max_stretch = 1.0 + 2.0 * area / (border * border);
    result.status =
        result.max_stretch > abort ? ExtractionStatus::kAborted : ExtractionStatus::kExtracted;
    result.face_max_stretch.assign(faces.size(), result.max_stretch);
    return result;
  };
}

/// Faces of final piece `p` of `r` and the kept cut edges inside it.
struct FinalPiece {
  std::vector<std::uint32_t> faces;
  std::vector<MeshEdge> cuts;
};

FinalPiece final_piece(const UnfoldResult& r, const CutGraph& graph, std::size_t p) {
  const auto piece = static_cast<std::int32_t>(p);
  FinalPiece out;
  for (std::uint32_t f = 0; f < r.piece_of_face.size(); ++f)
    if (r.piece_of_face[f] == piece) out.faces.push_back(f);
  for (std::uint32_t k : r.kept_polylines)
    for (std::size_t e = 0; e < graph.polylines[k].edges.size(); ++e) {
      const auto [f0, f1] = graph.polylines[k].edge_faces[e];
      if (r.piece_of_face[f0] == piece && r.piece_of_face[f1] == piece)
        out.cuts.push_back(graph.polylines[k].edges[e]);
    }
  return out;
}

struct SphereCase {
  IndexedMesh mesh = testing::make_icosphere(40, 3);
  std::vector<std::int32_t> patches = testing::direction_patches(mesh, 16);
  CutGraph graph = build_cut_graph(mesh, patches);
};

TEST(UnfoldGreedy, RemovesCutsAndKeepsEveryPieceFeasible) {
  SphereCase s;
  const PieceEvaluator evaluate = geometric_evaluator(s.mesh);
  UnfoldOptions options;
  options.max_stretch = 1.25;
  const UnfoldResult r = run_unfolder(s.mesh, s.patches, s.graph, evaluate, options);
  EXPECT_TRUE(r.initial_feasible);
  EXPECT_LT(r.pieces, 16u);
  EXPECT_LT(r.total_cut_length_mm, r.initial_cut_length_mm);
  EXPECT_LE(r.max_stretch, options.max_stretch);
  EXPECT_GT(r.stale_evaluations, 0u);  // mailboxing happened
  EXPECT_GT(r.aborted_evaluations, 0u);
  EXPECT_EQ(r.history.size(),
            1 + s.graph.polylines.size() - r.kept_polylines.size());  // one cut per step
  for (std::size_t i = 1; i < r.history.size(); ++i)
    EXPECT_LT(r.history[i].total_cut_length_mm, r.history[i - 1].total_cut_length_mm);
  // Independently re-score every final piece: each is within the limit.
  for (std::size_t p = 0; p < r.pieces; ++p) {
    const FinalPiece piece = final_piece(r, s.graph, p);
    EXPECT_LE(evaluate(piece.faces, piece.cuts, 1e9).max_stretch, options.max_stretch)
        << "piece " << p;
  }
}

TEST(UnfoldGreedy, SameResultForTwoRunsAndForOneOrTwoThreads) {
  SphereCase s;
  const PieceEvaluator evaluate = geometric_evaluator(s.mesh);
  UnfoldOptions one;
  one.max_stretch = 1.25;
  one.threads = 1;
  UnfoldOptions two = one;
  two.threads = 2;
  const UnfoldResult a = run_unfolder(s.mesh, s.patches, s.graph, evaluate, one);
  const UnfoldResult b = run_unfolder(s.mesh, s.patches, s.graph, evaluate, two);
  const UnfoldResult c = run_unfolder(s.mesh, s.patches, s.graph, evaluate, two);
  for (const UnfoldResult* other : {&b, &c}) {
    EXPECT_EQ(a.kept_polylines, other->kept_polylines);
    EXPECT_EQ(a.piece_of_face, other->piece_of_face);
    EXPECT_EQ(a.evaluations, other->evaluations);
    EXPECT_EQ(a.max_stretch, other->max_stretch);
  }
}

TEST(UnfoldGreedy, LimitTooLowKeepsTheInitialLayoutWithAWarning) {
  SphereCase s;
  UnfoldOptions options;
  options.max_stretch = 1.0001;
  const UnfoldResult r =
      run_unfolder(s.mesh, s.patches, s.graph, geometric_evaluator(s.mesh), options);
  EXPECT_EQ(r.pieces, 16u);
  EXPECT_EQ(r.kept_polylines.size(), s.graph.polylines.size());
  EXPECT_DOUBLE_EQ(r.total_cut_length_mm, r.initial_cut_length_mm);
  EXPECT_THAT(r.warnings, ::testing::Contains(::testing::HasSubstr("no cut could be removed")));
}

TEST(UnfoldGreedy, NeverClosesTheMoldCompletely) {
  SphereCase s;
  UnfoldOptions options;
  options.max_stretch = 1e6;  // anything with a border comes off
  const UnfoldResult r =
      run_unfolder(s.mesh, s.patches, s.graph, geometric_evaluator(s.mesh), options);
  EXPECT_EQ(r.pieces, 1u);
  EXPECT_GE(r.kept_polylines.size(), 1u);  // a closed shell could not come off
}

/// A standard pull that frees single patches only: every piece of more than `max_faces` faces
/// stays on the cast.
PieceEvaluator single_patches_only(const PieceEvaluator& evaluate, std::size_t max_faces) {
  return [evaluate, max_faces](const std::vector<std::uint32_t>& faces,
                               const std::vector<MeshEdge>& cuts, double abort) {
    if (faces.size() > max_faces) return PieceEvaluation{ExtractionStatus::kInfeasible, 1e9, {}};
    return evaluate(faces, cuts, abort);
  };
}

TEST(UnfoldGreedy, AMergeThatFailsInFullGetsTheGentlePullAndItsPieceSaysSo) {
  SphereCase s;
  std::map<std::int32_t, std::size_t> patch_faces;
  for (std::int32_t p : s.patches) ++patch_faces[p];
  std::size_t largest = 0;
  for (const auto& [p, n] : patch_faces) largest = std::max(largest, n);
  const PieceEvaluator standard = single_patches_only(geometric_evaluator(s.mesh), largest);
  UnfoldOptions options;
  options.max_stretch = 1.25;
  const UnfoldResult alone = run_unfolder(s.mesh, s.patches, s.graph, standard, options);
  EXPECT_EQ(alone.pieces, 16u);
  EXPECT_EQ(alone.gentle_evaluations, 0u);
  EXPECT_THAT(alone.piece_gentle, ::testing::Each(false));

  std::atomic<int> below_the_limit{0};
  const PieceEvaluator gentle = geometric_evaluator(s.mesh);
  options.gentle_evaluate = [&](const std::vector<std::uint32_t>& faces,
                                const std::vector<MeshEdge>& cuts, double abort) {
    if (abort < options.max_stretch) ++below_the_limit;  // the second try runs in full
    return gentle(faces, cuts, abort);
  };
  const UnfoldResult r = run_unfolder(s.mesh, s.patches, s.graph, standard, options);
  EXPECT_EQ(below_the_limit.load(), 0);
  EXPECT_GT(r.gentle_evaluations, 0u);
  EXPECT_GT(r.gentle_rescues, 0u);
  EXPECT_LE(r.gentle_rescues, r.gentle_evaluations);
  EXPECT_LT(r.pieces, alone.pieces);  // merges the standard pull refused went through
  ASSERT_EQ(r.piece_gentle.size(), r.pieces);
  EXPECT_THAT(r.piece_gentle, ::testing::Contains(true));
  // A merged piece that closed a cut afterwards was freed by the standard pull only if it could
  // be; here it cannot, so every piece of more than one patch records the gentle pull.
  for (std::size_t p = 0; p < r.pieces; ++p) {
    if (std::count(r.piece_of_face.begin(), r.piece_of_face.end(), static_cast<std::int32_t>(p)) >
        static_cast<std::ptrdiff_t>(largest)) {
      EXPECT_TRUE(r.piece_gentle[p]) << "piece " << p;
    }
  }
  // Every final piece comes off within the limit under the pull it records.
  for (std::size_t p = 0; p < r.pieces; ++p) {
    const FinalPiece piece = final_piece(r, s.graph, p);
    const PieceEvaluator& pull = r.piece_gentle[p] ? gentle : standard;
    EXPECT_LE(pull(piece.faces, piece.cuts, 1e9).max_stretch, options.max_stretch) << "piece " << p;
  }
  // Still the same on one thread and on two.
  UnfoldOptions one = options, two = options;
  one.threads = 1;
  two.threads = 2;
  const UnfoldResult a = run_unfolder(s.mesh, s.patches, s.graph, standard, one);
  const UnfoldResult b = run_unfolder(s.mesh, s.patches, s.graph, standard, two);
  EXPECT_EQ(a.kept_polylines, b.kept_polylines);
  EXPECT_EQ(a.piece_gentle, b.piece_gentle);
  EXPECT_EQ(a.evaluations, b.evaluations);
}

TEST(UnfoldGreedy, TheGentlePullHalvesTheForcesAndDoublesTheSteps) {
  ExtractionOptions standard;
  standard.max_steps = 300;
  standard.extremity_starts = 3;
  const ExtractionOptions gentle = gentle_pull(standard);
  EXPECT_DOUBLE_EQ(gentle.detach_acceleration, standard.detach_acceleration / 2);
  EXPECT_DOUBLE_EQ(gentle.move_acceleration, standard.move_acceleration / 2);
  EXPECT_EQ(gentle.max_steps, 600);
  EXPECT_EQ(gentle.iterations_per_step, standard.iterations_per_step);
  EXPECT_EQ(gentle.extremity_starts, 0);  // from the border only: the peels ran before it
}

/// A pull whose seed's start frees single patches only; a piece of more patches comes off as
/// `evaluate` scores it, from free end `start` at `start_point_mm` (what a peel reports).
PieceEvaluator peeled_beyond(const PieceEvaluator& evaluate, std::size_t max_faces, int start,
                             const Eigen::Vector3d& start_point_mm) {
  return [=](const std::vector<std::uint32_t>& faces, const std::vector<MeshEdge>& cuts,
             double abort) {
    PieceEvaluation e = evaluate(faces, cuts, abort);
    if (faces.size() > max_faces) {
      e.start = start;
      e.start_point_mm = start_point_mm;
    }
    return e;
  };
}

TEST(UnfoldGreedy, EveryPieceRecordsTheStartThatFreedItAndPeelRescuesAreCounted) {
  SphereCase s;
  std::map<std::int32_t, std::size_t> patch_faces;
  for (std::int32_t p : s.patches) ++patch_faces[p];
  std::size_t largest = 0;
  for (const auto& [p, n] : patch_faces) largest = std::max(largest, n);
  UnfoldOptions options;
  options.max_stretch = 1.25;
  const Eigen::Vector3d tip(1, 2, 3);
  const UnfoldResult r =
      run_unfolder(s.mesh, s.patches, s.graph,
                   peeled_beyond(geometric_evaluator(s.mesh), largest, 2, tip), options);
  ASSERT_LT(r.pieces, 16u);  // merges went through
  ASSERT_EQ(r.piece_start.size(), r.pieces);
  ASSERT_EQ(r.piece_start_point_mm.size(), r.pieces);
  ASSERT_EQ(r.face_start.size(), s.mesh.triangles.size());
  EXPECT_GT(r.peel_rescues, 0u);
  for (std::size_t p = 0; p < r.pieces; ++p) {
    const auto faces =
        std::count(r.piece_of_face.begin(), r.piece_of_face.end(), static_cast<std::int32_t>(p));
    const bool merged = faces > static_cast<std::ptrdiff_t>(largest);
    EXPECT_EQ(r.piece_start[p], merged ? 2 : 0) << "piece " << p;
    EXPECT_EQ(r.piece_start_point_mm[p], merged ? tip : Eigen::Vector3d::Zero()) << "piece " << p;
  }
  for (std::size_t f = 0; f < r.face_start.size(); ++f)
    EXPECT_EQ(r.face_start[f], r.piece_start[static_cast<std::size_t>(r.piece_of_face[f])]);
  // The seed's pull everywhere: every piece from the border, no peel rescue.
  const UnfoldResult seed =
      run_unfolder(s.mesh, s.patches, s.graph, geometric_evaluator(s.mesh), options);
  EXPECT_THAT(seed.piece_start, ::testing::Each(0));
  EXPECT_EQ(seed.peel_rescues, 0u);
  EXPECT_EQ(seed.kept_polylines, r.kept_polylines);  // the start changes the record, not the score
}

// --- with the real extraction simulation -------------------------------------------------------

ExtractionOptions fast_simulation() {
  ExtractionOptions o;
  o.target_edge_mm = 0;  // simulate on the input faces (already uniform)
  o.max_steps = 400;
  return o;
}

TEST(UnfoldSimulation, SphereEndsAsOnePieceWithAShortCutTheSameOnAnyThreadCount) {
  const IndexedMesh sphere = testing::make_icosphere(40, 2);
  const std::vector<std::int32_t> patches = testing::direction_patches(sphere, 8);
  const CutGraph graph = build_cut_graph(sphere, patches);
  const ExtractionCast cast(sphere);
  const PieceEvaluator evaluate = simulation_evaluator(cast, sphere, fast_simulation());
  UnfoldOptions options;
  options.threads = 2;
  const UnfoldResult r = run_unfolder(sphere, patches, graph, evaluate, options);
  EXPECT_TRUE(r.initial_feasible) << (r.warnings.empty() ? "" : r.warnings.front());
  EXPECT_EQ(r.pieces, 1u);
  EXPECT_LT(r.total_cut_length_mm, 0.5 * r.initial_cut_length_mm);
  EXPECT_LE(r.max_stretch, options.max_stretch);

  // Re-simulated independently (a cast built anew, the piece rebuilt from the layout): it comes
  // off.
  const ExtractionCast fresh_cast(sphere);
  std::vector<std::uint32_t> faces(sphere.triangles.size());
  std::iota(faces.begin(), faces.end(), 0u);
  std::vector<MeshEdge> cuts;
  for (std::uint32_t k : r.kept_polylines)
    cuts.insert(cuts.end(), graph.polylines[k].edges.begin(), graph.polylines[k].edges.end());
  const ExtractionResult again =
      simulate_extraction(fresh_cast, make_mold_piece(sphere, faces, cuts).mesh, fast_simulation());
  EXPECT_TRUE(again.extracted());
  EXPECT_LE(again.max_principal_stretch, options.max_stretch);

  // One thread gives the same layout.
  options.threads = 1;
  const UnfoldResult single = run_unfolder(sphere, patches, graph, evaluate, options);
  EXPECT_EQ(single.kept_polylines, r.kept_polylines);
  EXPECT_EQ(single.evaluations, r.evaluations);
  EXPECT_EQ(single.max_stretch, r.max_stretch);
}

TEST(UnfoldSimulation, TorusCutOpensTheHandle) {
  const int ring = 32, tube = 12;
  const IndexedMesh torus = testing::make_torus(40, 14, ring, tube);
  const std::vector<std::int32_t> patches = testing::torus_grid_patches(ring, tube, 8, 3);
  const CutGraph graph = build_cut_graph(torus, patches);
  const ExtractionCast cast(torus);
  const PieceEvaluator evaluate = simulation_evaluator(cast, torus, fast_simulation());
  const UnfoldResult r = run_unfolder(torus, patches, graph, evaluate, {});
  // Every face belongs to one of the pieces, and no piece is empty.
  ASSERT_EQ(r.piece_of_face.size(), torus.triangles.size());
  std::vector<std::size_t> faces_of_piece(r.pieces, 0);
  for (const std::int32_t p : r.piece_of_face) {
    ASSERT_GE(p, 0);
    ASSERT_LT(static_cast<std::size_t>(p), r.pieces);
    ++faces_of_piece[static_cast<std::size_t>(p)];
  }
  for (std::size_t p = 0; p < r.pieces; ++p)
    EXPECT_GT(faces_of_piece[p], 0u) << "piece " << p << " is empty";
  EXPECT_LT(r.total_cut_length_mm, r.initial_cut_length_mm);
  // Every final piece, slit along the kept cuts, has genus 0: the handle is cut.
  for (std::size_t p = 0; p < r.pieces; ++p) {
    std::vector<std::uint32_t> faces;
    for (std::uint32_t f = 0; f < r.piece_of_face.size(); ++f)
      if (r.piece_of_face[f] == static_cast<std::int32_t>(p)) faces.push_back(f);
    std::vector<MeshEdge> cuts;
    for (std::uint32_t k : r.kept_polylines)
      cuts.insert(cuts.end(), graph.polylines[k].edges.begin(), graph.polylines[k].edges.end());
    EXPECT_EQ(testing::genus_with_boundary(make_mold_piece(torus, faces, cuts).mesh), 0)
        << "piece " << p;
  }
}

}  // namespace
}  // namespace flexcast
