// `flexmold check` as a user runs it: exit codes, the JSON contract of DESIGN.md, unit inference,
// and one clear stderr line for each kind of bad input.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "helpers/test_meshes.h"
#include "helpers/tool_runner.h"
#include "io/mesh_writer.h"

namespace flexcast {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

class CheckCommandTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("flexcast_check_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  testing::ToolRun flexmold(const std::string& args) { return testing::run_flexmold(args, dir_); }
  static std::string slurp(const std::filesystem::path& p) { return testing::slurp(p); }
  std::string write(const std::string& name, const IndexedMesh& mesh) {
    write_mesh(mesh, dir_ / name);
    return (dir_ / name).string();
  }
  std::string write_bytes(const std::string& name, const std::string& bytes) {
    std::ofstream(dir_ / name, std::ios::binary) << bytes;
    return (dir_ / name).string();
  }
  std::filesystem::path dir_;
};

TEST_F(CheckCommandTest, ValidSampleExitsZeroWithTheJsonContract) {
  const testing::ToolRun run = flexmold("check " + testing::sample_path("spot.obj").string() + " --size-mm 120 --json");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json j = nlohmann::json::parse(run.out);
  for (const char* key : {"vertices", "faces", "components", "genus", "manifold", "orientable", "watertight",
                          "self_intersections", "volume_ml", "area_cm2", "bbox_mm", "units", "warnings", "errors"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["faces"], 5856);
  EXPECT_EQ(j["genus"], 0);
  EXPECT_EQ(j["components"], 1);
  EXPECT_TRUE(j["manifold"].get<bool>());
  EXPECT_TRUE(j["errors"].empty());
  EXPECT_NEAR(j["bbox_mm"]["size"].get<std::vector<double>>()[2], 120.0, 1e-6);
}

TEST_F(CheckCommandTest, UnitsAutoSaysWhatItInferred) {
  const testing::ToolRun run = flexmold("check " + write("small.obj", testing::make_cube(0.1)) + " --units auto");
  EXPECT_EQ(run.exit_code, 0) << run.err;
  EXPECT_THAT(run.out, HasSubstr("units: inferred m"));
  EXPECT_THAT(run.out, HasSubstr("100.00 x 100.00 x 100.00 mm"));
  EXPECT_THAT(run.out, HasSubstr("volume 1000.000 ml"));
}

TEST_F(CheckCommandTest, SizeWarningsDoNotFailTheCheck) {
  const testing::ToolRun run = flexmold("check " + write("big.stl", testing::make_cube(1.0)));  // 1 m cube
  EXPECT_EQ(run.exit_code, 0) << run.err;
  EXPECT_THAT(run.out, HasSubstr("warning: the largest dimension (along x) is 1000 mm, outside the castable range"));
}

// Issue 24: a thin axis is not a size problem, and the size warning comes once, for the largest.
TEST_F(CheckCommandTest, SizeWarningIsAboutTheLargestDimensionOnly) {
  IndexedMesh coin = testing::make_cube(1.0);
  for (Eigen::Vector3d& p : coin.positions) p = p.cwiseProduct(Eigen::Vector3d(100, 100, 4));
  const testing::ToolRun run = flexmold("check " + write("coin.obj", coin) + " --units mm --size-mm 90");
  EXPECT_EQ(run.exit_code, 0) << run.err;
  EXPECT_THAT(run.out, Not(HasSubstr("warning: ")));
  const testing::ToolRun big = flexmold("check " + write("slab.obj", coin) + " --units mm --size-mm 400");
  EXPECT_EQ(big.out.find("outside the castable range"), big.out.rfind("outside the castable range")) << big.out;
  EXPECT_THAT(big.out, HasSubstr("the largest dimension (along x) is 400 mm"));
}

TEST_F(CheckCommandTest, EachDefectExitsTwoNamingCountAndExample) {
  struct Case {
    const char* name;
    IndexedMesh mesh;
    const char* expected;
  };
  const std::vector<Case> cases = {
      {"holes.obj", testing::make_open_box(), "1 holes (4 boundary edges)"},
      {"fin.obj", testing::make_non_manifold_edge(), "1 non-manifold edges"},
      {"flip.obj", testing::make_flipped_face(), "1 faces oriented against their neighbours, e.g. face 0"},
      {"overlap.obj", testing::make_overlapping_cubes(), "pairs of faces intersect, e.g. faces"},
      {"two.obj", testing::make_two_components(), "2 connected components"},
  };
  for (const Case& c : cases) {
    const testing::ToolRun run = flexmold("check " + write(c.name, c.mesh) + " --units cm");
    EXPECT_EQ(run.exit_code, 2) << c.name;
    EXPECT_THAT(run.err, HasSubstr(c.expected)) << c.name;
    EXPECT_THAT(run.out, HasSubstr("INVALID")) << c.name;
  }
}

TEST_F(CheckCommandTest, BadFilesExitTwoAndMissingFilesExitOne) {
  EXPECT_EQ(flexmold("check " + write_bytes("empty.stl", "")).exit_code, 2);
  const testing::ToolRun random = flexmold("check " + write_bytes("random.ply", std::string("\x13\x99garbage\xff\x00", 12)));
  EXPECT_EQ(random.exit_code, 2);
  EXPECT_THAT(random.err, HasSubstr("not a PLY file"));
  const testing::ToolRun nan = flexmold("check " + write_bytes("nan.obj", "v 0 0 0\nv 1 0 nan\nv 0 1 0\nf 1 2 3\n"));
  EXPECT_EQ(nan.exit_code, 2);
  EXPECT_THAT(nan.err, HasSubstr("e.g. vertex 1"));
  const testing::ToolRun missing = flexmold("check " + (dir_ / "nope.obj").string());
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_THAT(missing.err, HasSubstr("no such file"));
  // Issue 24: a folder and a text file renamed .stl are named for what they are.
  std::filesystem::create_directories(dir_ / "scans");
  const testing::ToolRun folder = flexmold("check " + (dir_ / "scans").string());
  EXPECT_EQ(folder.exit_code, 1);
  EXPECT_THAT(folder.err, HasSubstr("is a directory"));
  const testing::ToolRun renamed = flexmold("check " + write_bytes("notes.stl", std::string(300, 'x') + "\nmore text\n"));
  EXPECT_EQ(renamed.exit_code, 2);
  EXPECT_THAT(renamed.err, HasSubstr("neither binary nor ASCII STL"));
}

TEST_F(CheckCommandTest, UsageErrorsExitOne) {
  EXPECT_EQ(flexmold("check").exit_code, 1);
  const testing::ToolRun two = flexmold("check a.obj b.obj");
  EXPECT_EQ(two.exit_code, 1);
  EXPECT_THAT(two.err, HasSubstr("2 meshes given (a.obj, b.obj); check takes one"));
  const testing::ToolRun zero = flexmold("check x.obj --size-mm 0");
  EXPECT_EQ(zero.exit_code, 1);
  EXPECT_THAT(zero.err, HasSubstr("--size-mm must be a positive number"));
  const testing::ToolRun unknown = flexmold("check x.obj --colour red");
  EXPECT_EQ(unknown.exit_code, 1);
  EXPECT_THAT(unknown.err, HasSubstr("unknown option --colour"));
  EXPECT_THAT(flexmold("check x.obj --units furlong").err, HasSubstr("expected auto, m, cm or mm"));
  EXPECT_EQ(flexmold("frobnicate").exit_code, 1);
  EXPECT_EQ(flexmold("--help").exit_code, 0);
  const testing::ToolRun version = flexmold("--version");
  EXPECT_EQ(version.exit_code, 0);
  EXPECT_THAT(version.out, ::testing::MatchesRegex("flexmold [0-9]+\\.[0-9]+.* \\(commit [0-9a-f]+(-dirty)?\\)\n"));
}

}  // namespace
}  // namespace flexcast
