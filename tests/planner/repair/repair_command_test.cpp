// `flexmold repair` as a user runs it: the defective development meshes (when ../shared exists)
// and files built in code come out passing `flexmold check`; bad input gets check's errors.

#include <gtest/gtest.h>
#include <stdlib.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "planner/io/mesh_writer.h"
#include "tests/planner/helpers/test_meshes.h"
#include "tests/planner/helpers/tool_runner.h"

namespace flexcast {
namespace {

using testing::run_flexmold;

class RepairCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    char pattern[] = "/tmp/repair_command_XXXXXX";
    ASSERT_NE(mkdtemp(pattern), nullptr);
    dir_ = pattern;
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::string write(const IndexedMesh& mesh, const std::string& name) {
    const std::filesystem::path path = dir_ / name;
    write_mesh(mesh, path);
    return path.string();
  }
  std::string write_text(const std::string& text, const std::string& name) {
    const std::filesystem::path path = dir_ / name;
    std::ofstream(path) << text;
    return path.string();
  }

  std::filesystem::path dir_;
};

// The part of a tool's error line after "flexmold COMMAND: ".
std::string message_after_command(const std::string& err) {
  const std::size_t colon = err.find(": ");
  return colon == std::string::npos ? err : err.substr(colon + 2);
}

TEST_F(RepairCommand, DefectiveSharedMeshesRepairToMeshesThatPassCheck) {
  const auto shared = testing::shared_meshes_dir();
  if (!shared || !std::filesystem::is_directory(*shared / "defective"))
    GTEST_SKIP() << "../shared/meshes/defective is absent (a plain clone): nothing to repair";
  for (const char* name : {"wingnut.obj", "cow-low-resolution.obj", "brucewick.obj"}) {
    SCOPED_TRACE(name);
    const std::string in = (*shared / "defective" / name).string(),
                      out = (dir_ / "fixed.ply").string();
    const auto check_before = run_flexmold("check " + in + " --size-mm 120", dir_);
    ASSERT_EQ(check_before.exit_code, 2) << "the defective mesh should fail check";
    const auto repaired =
        run_flexmold("repair " + in + " -o " + out + " --size-mm 120 --json", dir_);
    ASSERT_EQ(repaired.exit_code, 0) << repaired.err;
    const nlohmann::json report = nlohmann::json::parse(repaired.out);
    EXPECT_GT(report["before"]["self_intersections"].get<int>(), 0);
    EXPECT_EQ(report["after"]["self_intersections"].get<int>(), 0);
    const double before = report["volume_before_ml"], after = report["volume_after_ml"];
    EXPECT_NEAR(after, before, 0.01 * before) << "the inputs are closed: the volume must hold";
    EXPECT_GT(report["deviation"]["samples"].get<int>(), 0);
    // Issue 20: the bound holds where the input was valid, and the face count stays near the
    // input's (the level-set rebuild gave 0.22-0.45 mm and up to 15 times the faces).
    EXPECT_TRUE(report["deviation"]["within_bound"].get<bool>()) << report["deviation"];
    const double faces_before = report["faces_before"], faces_after = report["faces_after"];
    EXPECT_NEAR(faces_after, faces_before, 0.05 * faces_before);
    // Cut and patched where they intersect, not rebuilt; the patches stay near the input surface.
    EXPECT_FALSE(report["rebuilt"].get<bool>());
    EXPECT_GT(report["faces_cut"].get<int>(), 0);
    EXPECT_LT(report["patch_deviation_mm"].get<double>(), 1.0);
    const auto check_after = run_flexmold("check " + out + " --units mm", dir_);
    EXPECT_EQ(check_after.exit_code, 0) << check_after.err;
  }
}

TEST_F(RepairCommand, OpenBoxIsClosedAndPassesCheck) {
  IndexedMesh box = testing::make_open_box();
  scale_in_place(box, 0.06);  // metres, as the seed reads
  const std::string in = write(box, "open_box.stl"), out = (dir_ / "closed.obj").string();
  const auto repaired = run_flexmold("repair " + in + " -o " + out, dir_);
  ASSERT_EQ(repaired.exit_code, 0) << repaired.err;
  EXPECT_NE(repaired.out.find("hole 1: 4 edges, perimeter 240.000 mm"), std::string::npos)
      << repaired.out;
  EXPECT_NE(repaired.out.find("holes closed"), std::string::npos) << repaired.out;
  EXPECT_EQ(run_flexmold("check " + out + " --units mm", dir_).exit_code, 0);
}

TEST_F(RepairCommand, ValidMeshSaysNothingChanged) {
  const std::string in = write(testing::make_icosphere(0.03, 3), "sphere.ply"),
                    out = (dir_ / "same.ply").string();
  const auto repaired = run_flexmold("repair " + in + " -o " + out + " --json", dir_);
  ASSERT_EQ(repaired.exit_code, 0) << repaired.err;
  const nlohmann::json report = nlohmann::json::parse(repaired.out);
  EXPECT_FALSE(report["changed"].get<bool>());
  EXPECT_TRUE(report["changes"].empty());
  EXPECT_EQ(report["deviation"]["max_mm"].get<double>(), 0.0);
  EXPECT_TRUE(std::filesystem::exists(out));
}

TEST_F(RepairCommand, UnrepairableMeshExitsTwoAndWritesNothing) {
  const std::string in = write(testing::make_hemisphere(0.03, 3), "bowl.obj"),
                    out = (dir_ / "bowl_fixed.obj").string();
  const auto repaired = run_flexmold("repair " + in + " -o " + out, dir_);
  EXPECT_EQ(repaired.exit_code, 2);
  EXPECT_NE(repaired.err.find("cannot repair"), std::string::npos) << repaired.err;
  EXPECT_NE(repaired.err.find("too large to close faithfully"), std::string::npos) << repaired.err;
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST_F(RepairCommand, BadInputGetsTheErrorsOfCheck) {
  const std::string cases[] = {write_text("", "empty.stl"),
                               write_text("this is not a mesh\n", "garbage.obj"),
                               write_text("v 0 0 0\nv 1 0 nan\nv 0 1 0\nf 1 2 3\n", "nan.obj")};
  for (const std::string& in : cases) {
    SCOPED_TRACE(in);
    const auto check = run_flexmold("check " + in, dir_);
    const auto repair = run_flexmold("repair " + in + " -o " + (dir_ / "x.ply").string(), dir_);
    EXPECT_EQ(repair.exit_code, check.exit_code);
    EXPECT_EQ(repair.exit_code, 2);
    EXPECT_EQ(message_after_command(repair.err), message_after_command(check.err));
  }
}

TEST_F(RepairCommand, PlanStoppedByTheCheckNamesTheRepairCommand) {
  IndexedMesh box = testing::make_open_box();
  scale_in_place(box, 0.06);
  const std::string in = write(box, "open_box.obj");
  const auto plan = run_flexmold("plan " + in + " -o " + (dir_ / "job").string(), dir_);
  EXPECT_EQ(plan.exit_code, 2);
  EXPECT_NE(plan.err.find("flexmold repair " + in + " -o repaired.ply"), std::string::npos)
      << plan.err;
  EXPECT_NE(plan.err.find("--repair"), std::string::npos) << plan.err;
  EXPECT_FALSE(std::filesystem::exists(dir_ / "job" / "repaired.ply"));
}

TEST_F(RepairCommand, UsageErrorsExitOne) {
  const std::string in = write(testing::make_icosphere(0.03, 2), "s.ply");
  EXPECT_EQ(run_flexmold("repair " + in, dir_).exit_code, 1);  // no -o
  EXPECT_EQ(run_flexmold("repair " + in + " -o out.xyz", dir_).exit_code, 1);
  const auto bad = run_flexmold(
      "repair " + in + " -o " + (dir_ / "o.ply").string() + " --max-deviation-mm -1", dir_);
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("--max-deviation-mm"), std::string::npos) << bad.err;
}

}  // namespace
}  // namespace flexcast
