// Choosing the simulated copy of a layout: the coarse copy when its result is feasible, a finer one
// when it is not, the full layout when no edge length is asked, and the lowest stretch with the
// reasons when no result is feasible.

#include "unfold/simulation_resolution.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "helpers/test_meshes.h"
#include "helpers/tool_runner.h"
#include "unfold_layouts.h"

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
  const ResolutionRun run = unfold_at_coarsest_resolution(s.mesh, s.patches, s.graph, s.cast, {}, {}, 6.0);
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
  const ResolutionRun run = unfold_at_coarsest_resolution(s.mesh, s.patches, s.graph, s.cast, {}, o, 0.0);
  EXPECT_EQ(run.edge_mm, 0.0);
  EXPECT_EQ(run.simulated_faces, s.mesh.triangles.size());
  EXPECT_TRUE(run.notes.empty());
}

TEST(SimulationResolution, AResultOverTheLimitEverywhereKeepsTheLowestAndSaysWhy) {
  const Sphere s;
  UnfoldOptions o;
  o.max_stretch = 1.0001;  // no patch of a sphere comes off with 0.01 % stretch
  const ResolutionRun run = unfold_at_coarsest_resolution(s.mesh, s.patches, s.graph, s.cast, {}, o, 6.0);
  ASSERT_EQ(run.notes.size(), 3u);
  EXPECT_NE(run.notes[0].find("at 6 mm edges the layout ends over the limit (8 pieces"), std::string::npos) << run.notes[0];
  EXPECT_NE(run.notes[1].find("at 3 mm edges"), std::string::npos) << run.notes[1];
  EXPECT_NE(run.notes[2].find("on the full layout too"), std::string::npos) << run.notes[2];
  EXPECT_EQ(run.result.pieces, 8u);
  EXPECT_FALSE(run.result.initial_feasible);
  EXPECT_GT(run.evaluations_all_copies, run.result.evaluations);  // three copies were simulated
}

TEST(SimulationResolution, OnAnAlreadyCoarseScanTheUnfoldCommandFallsBackToAFinerCopy) {
  if (!testing::shared_meshes_dir()) GTEST_SKIP() << "../shared/meshes is absent (plain clone)";
  // The knight has 1,000 faces at 120 mm; decimated to 4 mm edges and simulated with 5 iterations
  // per step, it ends in 6 pieces at stretch 1.8; at 2 mm (998 faces) the result is within the
  // limit.
  const std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) / "flexcast_resolution_cli";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string knight = (*testing::shared_meshes_dir() / "decimated-knight.off").string();
  ASSERT_EQ(testing::run_flexmold("patchgen " + knight + " --units auto --size-mm 120 -o p.ply", dir).exit_code, 0);
  const testing::ToolRun run = testing::run_flexmold("unfold p.ply -o c.json --pd-iterations 5 --json", dir);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json summary = nlohmann::json::parse(run.out);
  EXPECT_EQ(summary["simulated_edge_mm"].get<double>(), 2.0);
  EXPECT_GT(summary["evaluations_all_copies"].get<std::size_t>(), summary["evaluations"].get<std::size_t>());
  EXPECT_TRUE(summary["initial_feasible"].get<bool>());
  EXPECT_LE(summary["max_stretch"].get<double>(), 1.5);
  ASSERT_FALSE(summary["warnings"].empty());
  EXPECT_NE(summary["warnings"][0].get<std::string>().find("simulated at 4 mm edges the layout ends over the limit (6 pieces"),
            std::string::npos) << summary["warnings"][0];
}

}  // namespace
}  // namespace flexcast
