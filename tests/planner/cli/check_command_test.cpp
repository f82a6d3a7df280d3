// `flexmold check` as a user runs it: exit codes, the JSON contract of DESIGN.md, unit inference,
// and one clear stderr line for each kind of bad input.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "planner/io/mesh_writer.h"
#include "tests/planner/helpers/test_meshes.h"
#include "tests/planner/helpers/tool_runner.h"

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
  const testing::ToolRun run =
      flexmold("check " + testing::sample_path("spot.obj").string() + " --size-mm 120 --json");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json j = nlohmann::json::parse(run.out);
  for (const char* key :
       {"vertices", "faces", "components", "genus", "manifold", "orientable", "watertight",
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
  const testing::ToolRun run =
      flexmold("check " + write("small.obj", testing::make_cube(0.1)) + " --units auto");
  EXPECT_EQ(run.exit_code, 0) << run.err;
  EXPECT_THAT(run.out, HasSubstr("units: inferred m"));
  EXPECT_THAT(run.out, HasSubstr("100.00 x 100.00 x 100.00 mm"));
  EXPECT_THAT(run.out, HasSubstr("volume 1000.000 ml"));
}

TEST_F(CheckCommandTest, SizeWarningsDoNotFailTheCheck) {
  const testing::ToolRun run =
      flexmold("check " + write("big.stl", testing::make_cube(1.0)));  // 1 m cube
  EXPECT_EQ(run.exit_code, 0) << run.err;
  EXPECT_THAT(
      run.out,
      HasSubstr("warning: the largest dimension (along x) is 1000 mm, outside the castable range"));
}

// Issue 24: a thin axis is not a size problem, and the size warning comes once, for the largest.
TEST_F(CheckCommandTest, SizeWarningIsAboutTheLargestDimensionOnly) {
  IndexedMesh coin = testing::make_cube(1.0);
  for (Eigen::Vector3d& p : coin.positions) p = p.cwiseProduct(Eigen::Vector3d(100, 100, 4));
  const testing::ToolRun run =
      flexmold("check " + write("coin.obj", coin) + " --units mm --size-mm 90");
  EXPECT_EQ(run.exit_code, 0) << run.err;
  EXPECT_THAT(run.out, Not(HasSubstr("warning: ")));
  const testing::ToolRun big =
      flexmold("check " + write("slab.obj", coin) + " --units mm --size-mm 400");
  EXPECT_EQ(big.out.find("outside the castable range"), big.out.rfind("outside the castable range"))
      << big.out;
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
      {"flip.obj", testing::make_flipped_face(),
       "1 faces oriented against their neighbours, e.g. face 0"},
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
  const testing::ToolRun random =
      flexmold("check " + write_bytes("random.ply", std::string("\x13\x99garbage\xff\x00", 12)));
  EXPECT_EQ(random.exit_code, 2);
  EXPECT_THAT(random.err, HasSubstr("not a PLY file"));
  const testing::ToolRun nan =
      flexmold("check " + write_bytes("nan.obj", "v 0 0 0\nv 1 0 nan\nv 0 1 0\nf 1 2 3\n"));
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
  const testing::ToolRun renamed =
      flexmold("check " + write_bytes("notes.stl", std::string(300, 'x') + "\nmore text\n"));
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
  EXPECT_THAT(zero.err, HasSubstr("--size-mm must be > 0 mm, got 0"));
  const testing::ToolRun unknown = flexmold("check x.obj --colour red");
  EXPECT_EQ(unknown.exit_code, 1);
  EXPECT_THAT(unknown.err, HasSubstr("unknown option --colour"));
  EXPECT_THAT(flexmold("check x.obj --units furlong").err, HasSubstr("expected auto, m, cm or mm"));
  EXPECT_EQ(flexmold("frobnicate").exit_code, 1);
  EXPECT_EQ(flexmold("--help").exit_code, 0);
  const testing::ToolRun version = flexmold("--version");
  EXPECT_EQ(version.exit_code, 0);
  EXPECT_THAT(version.out, ::testing::MatchesRegex(
                               "flexmold [0-9]+\\.[0-9]+.* \\(commit [0-9a-f]+(-dirty)?\\)\n"));
}

/// Two separate closed cubes (100 mm and 50 mm): the pieces of a mold.
IndexedMesh two_cube_pieces() {
  IndexedMesh a = testing::make_cube(100), b = testing::make_cube(50, Eigen::Vector3d(150, 0, 0));
  const auto offset = static_cast<std::uint32_t>(a.positions.size());
  a.positions.insert(a.positions.end(), b.positions.begin(), b.positions.end());
  for (Triangle t : b.triangles)
    a.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
  return a;
}

TEST_F(CheckCommandTest, MoldAllowsSeveralPiecesAndListsTheirVolumes) {
  const std::string pieces = write("mold.obj", two_cube_pieces());
  const testing::ToolRun text = flexmold("check --mold " + pieces);
  EXPECT_EQ(text.exit_code, 0) << text.err;
  EXPECT_THAT(text.out, HasSubstr("2 components"));
  EXPECT_THAT(text.out,
              HasSubstr("component 1: 12 faces, volume 1000.000 ml, 100.00 x 100.00 x 100.00 mm"));
  EXPECT_THAT(text.out, HasSubstr("component 2: 12 faces, volume 125.000 ml"));
  const testing::ToolRun json = flexmold("check --mold " + pieces + " --json");
  ASSERT_EQ(json.exit_code, 0) << json.err;
  const nlohmann::json j = nlohmann::json::parse(json.out);
  EXPECT_TRUE(j["mold"].get<bool>());
  ASSERT_EQ(j["component_list"].size(), 2u);
  EXPECT_NEAR(j["component_list"][0]["volume_ml"].get<double>(), 1000.0, 1e-9);
  EXPECT_NEAR(j["component_list"][1]["volume_ml"].get<double>(), 125.0, 1e-9);
  EXPECT_NEAR(j["volume_ml"].get<double>(), 1125.0, 1e-9);
  // The same file as an input mesh: two pieces are a defect.
  const testing::ToolRun input = flexmold("check " + pieces + " --units mm");
  EXPECT_EQ(input.exit_code, 2);
  EXPECT_THAT(input.err, HasSubstr("2 connected components"));
}

TEST_F(CheckCommandTest, MoldKeepsEveryOtherCheck) {
  // Pieces that intersect, a piece with a hole, an inside-out piece: the mold check still finds
  // what the input check finds (only the piece count is allowed).
  const testing::ToolRun overlap =
      flexmold("check --mold " + write("overlap.obj", testing::make_overlapping_cubes()));
  EXPECT_EQ(overlap.exit_code, 2);
  EXPECT_THAT(overlap.err, HasSubstr("pairs of faces intersect"));
  EXPECT_THAT(overlap.err, Not(HasSubstr("connected components")));
  const testing::ToolRun hole =
      flexmold("check --mold " + write("hole.obj", testing::make_open_box()));
  EXPECT_EQ(hole.exit_code, 2);
  EXPECT_THAT(hole.err, HasSubstr("1 holes"));
  IndexedMesh inverted = two_cube_pieces();
  for (std::size_t f = 12; f < 24; ++f)
    std::swap(inverted.triangles[f][1], inverted.triangles[f][2]);
  const testing::ToolRun inward =
      flexmold("check --mold " + write("inward.obj", inverted) + " --json");
  EXPECT_EQ(inward.exit_code, 0) << inward.err;  // a void inside a piece is legitimate: a warning
  EXPECT_THAT(inward.out, HasSubstr("inward_components"));
  EXPECT_THAT(inward.out, HasSubstr("component 2 (-125 ml)"));
  const testing::ToolRun both = flexmold("check --mold a.obj b.obj");
  EXPECT_EQ(both.exit_code, 1);
  EXPECT_THAT(both.err, HasSubstr("--mold a.obj and b.obj given; check takes one mesh"));
}

}  // namespace
}  // namespace flexcast
