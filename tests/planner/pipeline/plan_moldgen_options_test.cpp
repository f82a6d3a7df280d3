// `flexmold plan` passes the mold's options on to MoldGen: the cut gap (--gap-mm) and the lean
// mesh's error bound (--mesh-error-mm) reach flexmold.json, a changed one reruns MoldGen, and
// out-of-range values stop the plan before the first stage.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "planner/io/mesh_writer.h"
#include "tests/helpers/scratch_dir.h"
#include "tests/planner/helpers/test_meshes.h"
#include "tests/planner/helpers/tool_runner.h"

namespace flexcast {
namespace {

using ::testing::HasSubstr;

nlohmann::json mold_summary(const std::filesystem::path& job) {
  return nlohmann::json::parse(testing::slurp(job / "flexmold.json"));
}

TEST(PlanMoldGenOptions, GapAndMeshErrorReachMoldGen) {
  const testing::ScratchDir dir;
  const auto mesh = dir.path() / "ball.obj";
  write_mesh(testing::make_icosphere(30, 2), mesh);
  const auto job = dir.path() / "job";
  // At a 1 mm voxel MoldGen would widen a 0.3 mm gap to 1.8 mm: 2.2 mm is carved as asked.
  const std::string args =
      "plan " + mesh.string() + " --units mm -o " + job.string() + " --voxel-mm 1.0 --threads 1";
  const testing::ToolRun first =
      testing::run_flexmold(args + " --gap-mm 2.2 --mesh-error-mm 0", dir.path());
  ASSERT_EQ(first.exit_code, 0) << first.out << first.err;
  nlohmann::json mold = mold_summary(job);
  EXPECT_DOUBLE_EQ(mold.at("cut_gap_mm").get<double>(), 2.2);
  EXPECT_DOUBLE_EQ(mold.at("carved_cut_gap_mm").get<double>(), 2.2);
  EXPECT_DOUBLE_EQ(mold.at("mesh_error_mm").get<double>(), 0.0);
  EXPECT_EQ(mold.at("faces").get<std::size_t>(),
            mold.at("full_resolution_faces").get<std::size_t>());

  // Another bound reruns MoldGen (not the stages before it) and makes the mesh lean.
  const testing::ToolRun second =
      testing::run_flexmold(args + " --gap-mm 2.2 --mesh-error-mm 0.1", dir.path());
  ASSERT_EQ(second.exit_code, 0) << second.out << second.err;
  EXPECT_THAT(second.out, HasSubstr("unfold     up to date"));
  EXPECT_THAT(second.out, HasSubstr("moldgen    done"));
  mold = mold_summary(job);
  EXPECT_DOUBLE_EQ(mold.at("mesh_error_mm").get<double>(), 0.1);
  EXPECT_LT(mold.at("faces").get<std::size_t>(),
            mold.at("full_resolution_faces").get<std::size_t>() / 2);
}

TEST(PlanMoldGenOptions, RefusesABadGapOrBoundBeforeTheFirstStage) {
  const testing::ScratchDir dir;
  const auto mesh = dir.path() / "ball.obj";
  write_mesh(testing::make_icosphere(30, 1), mesh);
  const std::string plan = "plan " + mesh.string() + " --units mm -o ";
  for (const char* bad :
       {"--gap-mm 0", "--gap-mm -1", "--mesh-error-mm -0.01", "--mesh-error-mm 0.8"}) {
    SCOPED_TRACE(bad);
    const auto job = dir.path() / "job";
    const testing::ToolRun run = testing::run_flexmold(plan + job.string() + " " + bad, dir.path());
    EXPECT_EQ(run.exit_code, 1);
    EXPECT_THAT(run.err, HasSubstr(std::string(bad).substr(0, std::string(bad).find(' '))));
    EXPECT_FALSE(std::filesystem::exists(job / "check.json"));
  }
}

}  // namespace
}  // namespace flexcast
