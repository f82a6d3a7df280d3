// `plan` as a library call (pipeline/plan.h), without a shell: a sphere built in code is planned
// into a job folder, the result's numbers agree with the files, the progress names every stage
// in order, a second call runs nothing, and a library caller of a stage gets the command line's
// defaults (the same cut layout as `flexmold unfold` with no options).

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>

#include "planner/cli/exit_codes.h"
#include "planner/io/cut_layout.h"
#include "planner/io/mesh_writer.h"
#include "planner/patchgen/patchgen_command.h"
#include "planner/pipeline/plan.h"
#include "planner/unfolder/unfold_command.h"
#include "tests/helpers/scratch_dir.h"
#include "tests/planner/helpers/test_meshes.h"
#include "tests/planner/helpers/tool_runner.h"

namespace flexcast {
namespace {

using ::testing::ElementsAre;

// Records what plan() says, and prints nothing.
class RecordedProgress : public PlanProgress {
 public:
  void stage(std::size_t done, std::size_t total, const std::string& name,
             const std::string& state) override {
    if (state == "running" || state.rfind("up to date", 0) == 0) names.push_back(name);
    if (state.rfind("up to date", 0) == 0) ++skipped;
    last_done = done;
    last_total = total;
  }
  void unfold_progress(const UnfoldProgress&) override { ++unfold_steps; }
  std::vector<std::string> names;
  std::size_t skipped = 0, unfold_steps = 0, last_done = 0, last_total = 0;
};

nlohmann::json read_json(const std::filesystem::path& file) {
  std::ifstream in(file);
  return nlohmann::json::parse(in);
}

// A 30 mm icosphere of `subdivisions` written to DIR/ball.obj (mm), and plan's options for it.
PlanOptions ball_plan(const std::filesystem::path& dir, int subdivisions) {
  PlanOptions options;
  options.mesh = dir / "ball.obj";
  options.dir = dir / "job";
  options.unit = LengthUnit::kMillimetre;
  write_mesh(testing::make_icosphere(30, subdivisions), options.mesh);
  return options;
}

TEST(PlanLibrary, PlansASphereIntoAJobFolderAndResumes) {
  const testing::ScratchDir dir;
  PlanOptions options = ball_plan(dir.path(), 2);
  const std::filesystem::path job = options.dir;
  options.voxel_mm = 1.0;
  RecordedProgress progress;
  const PlanResult r = plan(options, progress);

  ASSERT_EQ(r.exit_code, 0) << r.failed_stage;
  EXPECT_TRUE(r.failed_stage.empty());
  EXPECT_THAT(progress.names,
              ElementsAre("check", "patchgen", "unfold", "moldgen", "supportgen", "recipe"));
  EXPECT_EQ(progress.last_done, progress.last_total) << "the report is the last step";
  EXPECT_GT(progress.unfold_steps, 0u);
  EXPECT_EQ(r.stages_run, 6u);
  for (const char* file : {"check.json", "patches.ply", "cut_layout.json", "flexmold.stl",
                           "flexmold.json", "support.stl", "recipe.json", "report.html"})
    EXPECT_TRUE(std::filesystem::exists(job / file)) << file;

  // The result's numbers are the files'.
  const CutLayout layout = read_cut_layout(job / "cut_layout.json");
  EXPECT_EQ(r.pieces, layout.pieces);
  EXPECT_GE(r.pieces, 1u);
  EXPECT_TRUE(r.feasible);
  EXPECT_LE(r.max_stretch, options.max_stretch);
  EXPECT_EQ(layout.max_stretch_limit, UnfoldOptions{}.max_stretch) << "the library's default";
  const nlohmann::json recipe = read_json(job / "recipe.json");
  EXPECT_EQ(r.pour_volume_ml, recipe.at("pour_volume_ml").get<double>());
  // The cast holds the 30 mm sphere (an icosphere of 2 subdivisions holds a little less) and the
  // pour channel and vents above it.
  const double sphere_ml = 4.0 / 3.0 * std::numbers::pi * 30 * 30 * 30 / 1000.0;
  EXPECT_GT(r.cast_volume_ml, 0.9 * sphere_ml);
  EXPECT_LT(r.cast_volume_ml, 1.1 * sphere_ml);
  EXPECT_NEAR(r.pour_volume_ml, r.cast_volume_ml * (1 + RecipeOptions{}.waste_fraction), 1e-9);

  // A second call finds every stage up to date, and gives the same numbers.
  RecordedProgress again;
  const PlanResult second = plan(options, again);
  ASSERT_EQ(second.exit_code, 0);
  EXPECT_EQ(second.stages_run, 0u);
  EXPECT_EQ(second.stages_skipped, 6u);
  EXPECT_EQ(second.pieces, r.pieces);
  EXPECT_EQ(second.pour_volume_ml, r.pour_volume_ml);
}

TEST(PlanLibrary, ALayoutOverTheLimitEndsThePlanWithExitThree) {
  const testing::ScratchDir dir;
  PlanOptions options = ball_plan(dir.path(), 1);
  options.max_stretch = 1.0001;
  PlanProgress quiet;
  const PlanResult r = plan(options, quiet);
  EXPECT_EQ(r.exit_code, kExitNotRemovable);
  EXPECT_EQ(r.failed_stage, "unfold");
  EXPECT_FALSE(std::filesystem::exists(options.dir / "flexmold.stl"));
}

// PatchGen's patches of a 30 mm icosphere (written to DIR/ball.obj) into DIR/patches.ply.
PatchgenStageOptions ball_patches(const std::filesystem::path& dir) {
  const std::filesystem::path mesh = dir / "ball.obj";
  write_mesh(testing::make_icosphere(30, 2), mesh);
  PatchgenStageOptions patchgen;
  patchgen.mesh = mesh;
  patchgen.output = dir / "patches.ply";
  patchgen.unit = LengthUnit::kMillimetre;
  run_patchgen_stage(patchgen);
  return patchgen;
}

// The layout `flexmold unfold PATCHES -o DIR/cli.json --quiet EXTRA` writes, as text.
std::string unfold_on_the_command_line(const std::filesystem::path& dir,
                                       const std::filesystem::path& patches,
                                       const std::string& extra) {
  const testing::ToolRun cli = testing::run_flexmold(
      "unfold " + patches.string() + " -o " + (dir / "cli.json").string() + " --quiet" + extra,
      dir);
  EXPECT_EQ(cli.exit_code, 0) << cli.err;
  return testing::slurp(dir / "cli.json");
}

// Also: smooth cuts are opt-in (UnfoldStageOptions::smooth_cuts, `--smooth-cuts`), so by default
// every cut point is a mesh vertex and no staircase tortuosity is recorded.
TEST(PlanLibrary, AStageCalledAsALibraryGetsTheCommandLinesDefaults) {
  const testing::ScratchDir dir;
  const PatchgenStageOptions patchgen = ball_patches(dir.path());

  UnfoldStageOptions unfold;
  unfold.patches = patchgen.output;
  unfold.output = dir.path() / "library.json";
  const UnfoldStageResult library = run_unfold_stage(unfold);
  EXPECT_EQ(unfold.extraction.iterations_per_step, 20) << "the unfold stage's tuned default";
  EXPECT_GE(library.layout.pieces, 1u);
  ASSERT_FALSE(library.layout.cuts.empty());
  EXPECT_EQ(library.layout.staircase_tortuosity, 0);
  for (const Cut& cut : library.layout.cuts)
    for (std::uint32_t v : cut.vertices) EXPECT_NE(v, kNoCutVertex) << "cut " << cut.id;

  EXPECT_EQ(unfold_on_the_command_line(dir.path(), patchgen.output, ""),
            testing::slurp(unfold.output))
      << "the library's defaults are the command line's";
}

// Asked for (UnfoldStageOptions::smooth_cuts, `--smooth-cuts`), the curves are tried and, when
// they verify, written with points inside faces and the mesh-edge cuts' tortuosity beside theirs.
TEST(PlanLibrary, SmoothCutsAreTriedOnlyWhenAskedFor) {
  const testing::ScratchDir dir;
  const PatchgenStageOptions patchgen = ball_patches(dir.path());
  UnfoldStageOptions unfold;
  unfold.patches = patchgen.output;
  unfold.output = dir.path() / "smooth.json";
  unfold.smooth_cuts = true;
  const UnfoldStageResult smooth = run_unfold_stage(unfold);
  EXPECT_GT(smooth.layout.staircase_tortuosity, smooth.layout.tortuosity);
  std::size_t inside_faces = 0;
  for (const Cut& cut : smooth.layout.cuts)
    inside_faces += std::count(cut.vertices.begin(), cut.vertices.end(), kNoCutVertex);
  EXPECT_GT(inside_faces, 0u);
  EXPECT_EQ(unfold_on_the_command_line(dir.path(), patchgen.output, " --smooth-cuts"),
            testing::slurp(unfold.output));
}

}  // namespace
}  // namespace flexcast
