// Choosing the simulated copy of a layout: the coarse copy when its result is feasible, a finer one
// when it is not, the full layout when no edge length is asked, the lowest stretch with the
// reasons when no result is feasible, and the copy with close junctions merged when it ends in
// fewer pieces.

#include "planner/unfolder/simulation_resolution.h"

#include <gtest/gtest.h>

#include <regex>

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>

#include "planner/io/cut_layout.h"
#include "planner/patchgen/patch_ply.h"
#include "tests/planner/helpers/test_meshes.h"
#include "tests/planner/helpers/tool_runner.h"
#include "tests/planner/unfolder/unfold_layouts.h"

namespace flexcast {
namespace {

struct Sphere {
  IndexedMesh mesh = testing::make_icosphere(40, 4);  // 5,120 faces of 2.6 mm edges
  std::vector<std::int32_t> patches = testing::direction_patches(mesh, 8);
  CutGraph graph = build_cut_graph(mesh, patches);
  ExtractionCast cast{mesh};
};

TEST(SimulationResolution, KeepsTheCoarseCopyWhenItsResultIsFeasible) {
  const Sphere s;
  const ResolutionRun run =
      unfold_at_coarsest_resolution(s.mesh, s.patches, s.graph, s.cast, {}, {}, RetryPolicy{6.0});
  EXPECT_EQ(run.edge_mm, 6.0);
  EXPECT_LT(run.simulated_faces, s.mesh.triangles.size() / 4);
  EXPECT_TRUE(run.notes.empty());
  EXPECT_EQ(run.result.pieces, 1u);  // a sphere opens in one piece
  EXPECT_EQ(run.result.piece_of_face.size(), s.mesh.triangles.size());  // lifted to the full layout
}

TEST(SimulationResolution, NoEdgeLengthMeansTheFullLayout) {
  const Sphere s;
  UnfoldOptions o;
  o.max_stretch = 1.0001;  // nothing comes off: the run is short
  const ResolutionRun run =
      unfold_at_coarsest_resolution(s.mesh, s.patches, s.graph, s.cast, {}, o, RetryPolicy{0.0});
  EXPECT_EQ(run.edge_mm, 0.0);
  EXPECT_EQ(run.simulated_faces, s.mesh.triangles.size());
  EXPECT_TRUE(run.notes.empty());
}

TEST(SimulationResolution, AResultOverTheLimitEverywhereKeepsTheLowestAndSaysWhy) {
  const Sphere s;
  UnfoldOptions o;
  o.max_stretch = 1.0001;  // no patch of a sphere comes off with 0.01 % stretch
  const ResolutionRun run =
      unfold_at_coarsest_resolution(s.mesh, s.patches, s.graph, s.cast, {}, o, RetryPolicy{6.0});
  ASSERT_EQ(run.notes.size(), 3u);
  EXPECT_NE(run.notes[0].find("at 6 mm edges the layout ends over the limit (8 pieces"),
            std::string::npos)
      << run.notes[0];
  EXPECT_NE(run.notes[1].find("at 3 mm edges"), std::string::npos) << run.notes[1];
  EXPECT_NE(run.notes[2].find("on the full layout too"), std::string::npos) << run.notes[2];
  EXPECT_EQ(run.result.pieces, 8u);
  EXPECT_FALSE(run.result.initial_feasible);
  EXPECT_GT(run.evaluations_all_copies, run.result.evaluations);  // three copies were simulated
}

// Length of the border between patches 1 and 3 of close_junction_patches; -1 if they do not touch.
double length_between_1_and_3(const CutGraph& graph) {
  const std::uint32_t k = testing::polyline_between(graph, {1, 3});
  return k < graph.polylines.size() ? graph.polylines[k].length_mm : -1;
}

TEST(SimulationResolution, JunctionsCloserThanAnEighthOfTheEdgeAreMergedInTheFirstCopy) {
  const IndexedMesh mesh = testing::make_icosphere(40, 5);  // edges of about 1.3 mm
  const ExtractionCast cast{mesh};
  // Simulated at 24 mm: a 3 mm border between two junctions is under an eighth of that, so the
  // copy that merges them is unfolded first, and the sphere comes off it in one piece.
  const std::vector<std::int32_t> close = testing::close_junction_patches(mesh, false, 1.3);
  const CutGraph close_graph = build_cut_graph(mesh, close);
  const double close_mm = length_between_1_and_3(close_graph);
  ASSERT_GT(close_mm, 0);
  ASSERT_LT(close_mm, 24.0 / 8);
  const ResolutionRun merged =
      unfold_at_coarsest_resolution(mesh, close, close_graph, cast, {}, {}, RetryPolicy{24.0});
  EXPECT_EQ(merged.merged_junctions, 1u);
  EXPECT_EQ(merged.result.pieces, 1u);
  EXPECT_TRUE(merged.notes.empty());
  // A longer border merges in the other copy, but the first keeps every junction and already
  // ends in one piece.
  const std::vector<std::int32_t> apart = testing::close_junction_patches(mesh, false, 3.0);
  const CutGraph apart_graph = build_cut_graph(mesh, apart);
  ASSERT_GT(length_between_1_and_3(apart_graph), 24.0 / 8);
  std::string why_not;
  const std::optional<SimulationProxy> other =
      make_simulation_proxy(mesh, apart, apart_graph, 0, why_not, 24.0, true);
  ASSERT_TRUE(other) << why_not;
  ASSERT_GE(other->merged_junctions, 1u);
  const ResolutionRun kept =
      unfold_at_coarsest_resolution(mesh, apart, apart_graph, cast, {}, {}, RetryPolicy{24.0});
  EXPECT_EQ(kept.merged_junctions, 0u);
  EXPECT_EQ(kept.result.pieces, 1u);
  EXPECT_TRUE(kept.notes.empty());
}

// PatchGen's layout of the 1,000-face knight at 120 mm, unfolded with `unfold_args`, in a fresh
// temporary folder. The tests of the copy's choice pass --verify-edge-mm 0: the verification that
// follows it (layout_verification_test.cpp) may restore cuts and change the pieces.
struct KnightRun {
  std::string patches, layout;  // p.ply and c.json in the folder
  testing::ToolRun run;
};

KnightRun unfold_knight(const std::string& folder, const std::string& unfold_args) {
  const std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) / folder;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string knight = (*testing::shared_meshes_dir() / "decimated-knight.off").string();
  KnightRun k{(dir / "p.ply").string(), (dir / "c.json").string(), {}};
  k.run = testing::run_flexmold(
      "patchgen " + knight + " --units auto --size-mm 120 -o " + k.patches, dir);
  if (k.run.exit_code == 0)
    k.run =
        testing::run_flexmold("unfold " + k.patches + " -o " + k.layout + " " + unfold_args, dir);
  return k;
}

TEST(SimulationResolution, OnAnAlreadyCoarseScanTheUnfoldCommandFallsBackToAFinerCopy) {
  if (!testing::shared_meshes_dir()) GTEST_SKIP() << "../shared/meshes is absent (plain clone)";
  // The knight has 1,000 faces at 120 mm; decimated to 4 mm edges and simulated with 10 iterations
  // per step, two of its patches stretch past 1.5 and stay apart; at 2 mm (998 faces) the result
  // is within the limit.
  const KnightRun k =
      unfold_knight("flexcast_resolution_cli", "--pd-iterations 10 --json --verify-edge-mm 0");
  ASSERT_EQ(k.run.exit_code, 0) << k.run.err;
  const nlohmann::json summary = nlohmann::json::parse(k.run.out);
  EXPECT_EQ(summary["simulated_edge_mm"].get<double>(), 2.0);
  EXPECT_GT(summary["evaluations_all_copies"].get<std::size_t>(),
            summary["evaluations"].get<std::size_t>());
  EXPECT_TRUE(summary["initial_feasible"].get<bool>());
  EXPECT_LE(summary["max_stretch"].get<double>(), 1.5);
  ASSERT_FALSE(summary["warnings"].empty());
  EXPECT_NE(summary["warnings"][0].get<std::string>().find(
                "simulated at 4 mm edges the layout ends over the limit ("),
            std::string::npos)
      << summary["warnings"][0];
}

TEST(SimulationResolution, AResultInSeveralPiecesIsTriedAgainWithCloseJunctionsMerged) {
  if (!testing::shared_meshes_dir()) GTEST_SKIP() << "../shared/meshes is absent (plain clone)";
  // At 15 iterations the knight's 4 mm copy ends in several pieces within the limit, so the copy
  // that merges its one pair of junctions closer than 4 mm is tried too, and the one with fewer
  // pieces is kept. (Which one wins moves with the last digits of the input: the stretch of an
  // evaluation is a maximum over every triangle and step.)
  const KnightRun k =
      unfold_knight("flexcast_resolution_merge", "--pd-iterations 15 --json --verify-edge-mm 0");
  ASSERT_EQ(k.run.exit_code, 0) << k.run.err;
  const nlohmann::json summary = nlohmann::json::parse(k.run.out);
  EXPECT_EQ(summary["simulated_edge_mm"].get<double>(), 4.0);
  EXPECT_LE(summary["max_stretch"].get<double>(), 1.5);
  EXPECT_GT(summary["evaluations_all_copies"].get<std::size_t>(),
            summary["evaluations"].get<std::size_t>());
  ASSERT_FALSE(summary["warnings"].empty());
  const std::string note = summary["warnings"][0].get<std::string>();
  std::smatch m;
  ASSERT_TRUE(std::regex_search(
      note, m,
      std::regex("the copy that keeps every junction ends in ([0-9]+) pieces; the copy with 1 "
                 "pair of close junctions merged in ([0-9]+) pieces")))
      << note;
  const std::size_t kept_all = std::stoul(m[1]), merged = std::stoul(m[2]);
  EXPECT_GT(kept_all, 1u) << "a single piece is not tried again";
  EXPECT_EQ(summary["pieces"].get<std::size_t>(), std::min(kept_all, merged));
  const bool merged_kept = merged < kept_all;
  EXPECT_EQ(note.substr(note.size() - 6), merged_kept ? ", kept" : "t kept") << note;
  EXPECT_EQ(summary["simulated_junction_merges"].get<std::size_t>(), merged_kept ? 1u : 0u);

  // On the full layout every candidate cut that was closed joins two patches of one piece.
  const PatchPly patches = read_patch_ply(k.patches);
  const CutLayout layout = read_cut_layout(k.layout);
  ASSERT_EQ(layout.pieces, summary["pieces"].get<std::size_t>());
  std::map<std::int32_t, std::int32_t> piece_of_patch;
  for (std::size_t f = 0; f < patches.mesh.triangles.size(); ++f) {
    const auto [it, fresh] =
        piece_of_patch.emplace(patches.patch_of_face[f], layout.piece_of_face[f]);
    ASSERT_EQ(it->second, layout.piece_of_face[f])
        << "patch " << it->first << " is split between pieces";
  }
  std::set<std::vector<std::uint32_t>> cut_chains;
  for (const Cut& cut : layout.cuts) cut_chains.insert(cut.vertices);
  for (const CutPolyline& line : build_cut_graph(patches.mesh, patches.patch_of_face).polylines) {
    if (!cut_chains.count(line.vertices)) {
      EXPECT_EQ(piece_of_patch.at(line.patches[0]), piece_of_patch.at(line.patches[1]))
          << "closed cut between patches " << line.patches[0] << " and " << line.patches[1];
    }
  }
}

}  // namespace
}  // namespace flexcast
