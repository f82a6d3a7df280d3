// `flexmold plan` resumes (docs/planner.md): a stage is skipped when the hash of its options and
// input files is the one stamped in DIR/.stamps and its outputs exist. So a failed stage, once
// fixed, is the first to run again; a changed mesh reruns everything; a deleted output reruns
// its stage (and the stages after it whose inputs it changed); --force reruns everything.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "planner/io/mesh_writer.h"
#include "tests/helpers/scratch_dir.h"
#include "tests/planner/helpers/test_meshes.h"
#include "tests/planner/helpers/tool_runner.h"

namespace flexcast {
namespace {

namespace fs = std::filesystem;

const std::vector<std::string> kStages = {"check",   "patchgen",   "unfold",
                                          "moldgen", "supportgen", "recipe"};

// What each stage did in one plan run, from its progress lines ("plan [##  ] 3/7 unfold     done
// in 1.2 s"): "ran" (done), "skipped" (up to date); a stage not reached is absent.
std::map<std::string, std::string> stage_outcomes(const std::string& out) {
  std::map<std::string, std::string> outcome;
  std::istringstream lines(out);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("plan [", 0) != 0) continue;
    std::istringstream words(line.substr(line.find("] ") + 2));
    std::string count, name, state;
    words >> count >> name >> state;
    if (state == "done") outcome[name] = "ran";
    if (state == "up") outcome[name] = "skipped";
  }
  return outcome;
}

// Every stage: `ran` for those named, `skipped` for the others.
std::map<std::string, std::string> ran_only(const std::vector<std::string>& ran) {
  std::map<std::string, std::string> outcome;
  for (const std::string& stage : kStages)
    outcome[stage] = std::find(ran.begin(), ran.end(), stage) != ran.end() ? "ran" : "skipped";
  return outcome;
}

// A stand-in for prusa-slicer that writes a short G-code with PrusaSlicer's estimate line (the
// resumption is under test, not the slicer; the real one takes half a minute per run here).
constexpr const char* kFastSlicer =
    "#!/bin/sh\n"
    "while [ $# -gt 0 ]; do [ \"$1\" = -o ] && out=\"$2\"; shift; done\n"
    "printf 'G28\\nG1 X10 F3000\\n; estimated printing time (normal mode) = 1h 2m 3s\\n' > "
    "\"$out\"\n";
constexpr const char* kFailingSlicer = "#!/bin/sh\necho 'slicer crashed' >&2\nexit 3\n";

class PlanResumeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    write_ball(30);
    install_slicer(fast_bin_, kFastSlicer);
  }
  void write_ball(double radius_mm) { write_mesh(testing::make_icosphere(radius_mm, 2), mesh_); }
  void install_slicer(const fs::path& bin, const char* script) {
    fs::create_directories(bin);
    std::ofstream(bin / "prusa-slicer") << script;
    fs::permissions(bin / "prusa-slicer", fs::perms::owner_all);
  }
  // One plan of the ball, small and coarse (2 patches) so a run takes seconds, with the
  // prusa-slicer found first in `bin`.
  testing::ToolRun plan(const std::string& extra = "") { return plan_with(fast_bin_, extra); }
  testing::ToolRun plan_with(const fs::path& bin, const std::string& extra = "") {
    const std::string args = "plan " + mesh_.string() + " --units mm -o " + job_.string() +
                             " --voxel-mm 1.0 --patches 2 " + extra;
    const fs::path out = dir_ / "stdout", err = dir_ / "stderr";
    const std::string command = "env PATH=" + bin.string() + ":" + std::getenv("PATH") + " " +
                                std::string(FLEXCAST_BUILD_DIR) + "/planner/flexmold " + args +
                                " >" + out.string() + " 2>" + err.string();
    const int status = std::system(command.c_str());
    testing::ToolRun run;
    run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    run.out = testing::slurp(out);
    run.err = testing::slurp(err);
    return run;
  }
  static std::string bytes(const fs::path& p) { return testing::slurp(p); }

  testing::ScratchDir dir_;
  fs::path mesh_ = dir_ / "ball.obj";
  fs::path job_ = dir_ / "job";
  fs::path fast_bin_ = dir_ / "bin";
};

TEST_F(PlanResumeTest, AFailedStageOnceFixedIsTheFirstToRunAgain) {
  // A slicer that fails: supportgen stops the plan after moldgen, with the stage's exit code.
  const fs::path failing_bin = dir_ / "failing_bin";
  install_slicer(failing_bin, kFailingSlicer);
  const testing::ToolRun failed = plan_with(failing_bin);
  ASSERT_EQ(failed.exit_code, 1) << failed.out << failed.err;
  EXPECT_THAT(failed.err, ::testing::HasSubstr("prusa-slicer failed"));
  const std::map<std::string, std::string> first = stage_outcomes(failed.out);
  EXPECT_EQ(first.at("moldgen"), "ran");
  EXPECT_EQ(first.count("supportgen"), 0u) << "supportgen must not be reported done";
  EXPECT_EQ(first.count("recipe"), 0u) << "the plan must stop at the failed stage";
  EXPECT_FALSE(fs::exists(job_ / "recipe.json"));

  const testing::ToolRun fixed = plan();
  ASSERT_EQ(fixed.exit_code, 0) << fixed.out << fixed.err;
  EXPECT_EQ(stage_outcomes(fixed.out), ran_only({"supportgen", "recipe"}));
  EXPECT_TRUE(fs::exists(job_ / "support.gcode"));
  EXPECT_TRUE(fs::exists(job_ / "report.html"));
}

TEST_F(PlanResumeTest, NothingUnchangedRerunsWhileForceAndAChangedMeshRerunEveryStage) {
  ASSERT_EQ(plan().exit_code, 0);
  const testing::ToolRun again = plan();
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(stage_outcomes(again.out), ran_only({}));
  const testing::ToolRun forced = plan("--force");
  ASSERT_EQ(forced.exit_code, 0) << forced.out << forced.err;
  EXPECT_EQ(stage_outcomes(forced.out), ran_only(kStages));
  const std::string mold_before = bytes(job_ / "flexmold.json");
  write_ball(32);  // the same file name, other contents
  const testing::ToolRun changed = plan();
  ASSERT_EQ(changed.exit_code, 0) << changed.out << changed.err;
  EXPECT_EQ(stage_outcomes(changed.out), ran_only(kStages));
  EXPECT_NE(bytes(job_ / "flexmold.json"), mold_before);
}

TEST_F(PlanResumeTest, ADeletedOutputRerunsItsStageAndWhatItsNewOutputChanges) {
  ASSERT_EQ(plan().exit_code, 0);
  const std::string stl_before = bytes(job_ / "flexmold.stl");
  const std::string json_before = bytes(job_ / "flexmold.json");
  fs::remove(job_ / "flexmold.stl");
  const testing::ToolRun second = plan();
  ASSERT_EQ(second.exit_code, 0) << second.out << second.err;
  ASSERT_TRUE(fs::exists(job_ / "flexmold.stl"));
  const std::map<std::string, std::string> outcome = stage_outcomes(second.out);
  EXPECT_EQ(outcome.at("check"), "skipped");
  EXPECT_EQ(outcome.at("patchgen"), "skipped");
  EXPECT_EQ(outcome.at("unfold"), "skipped");
  EXPECT_EQ(outcome.at("moldgen"), "ran");
  // The stages after it run again exactly when the rebuilt files differ (inputs are hashed).
  const bool same_mold =
      bytes(job_ / "flexmold.stl") == stl_before && bytes(job_ / "flexmold.json") == json_before;
  EXPECT_EQ(outcome.at("supportgen"), same_mold ? "skipped" : "ran");
  EXPECT_EQ(outcome.at("recipe"), bytes(job_ / "flexmold.json") == json_before ? "skipped" : "ran");

  // A deleted output of the last stage reruns that stage alone.
  fs::remove(job_ / "recipe.json");
  const testing::ToolRun third = plan();
  ASSERT_EQ(third.exit_code, 0) << third.out << third.err;
  EXPECT_EQ(stage_outcomes(third.out), ran_only({"recipe"}));
  EXPECT_TRUE(fs::exists(job_ / "recipe.json"));
}

}  // namespace
}  // namespace flexcast
