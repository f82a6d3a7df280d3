#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "planner/io/cut_layout.h"
#include "planner/io/mesh_reader.h"
#include "planner/io/mesh_writer.h"
#include "planner/moldgen/mold_summary.h"
#include "tests/planner/helpers/test_meshes.h"
#include "tests/planner/moldgen/mold_test_support.h"

namespace flexcast {
namespace {

namespace fs = std::filesystem;

struct CommandRun {
  int exit_code = -1;
  std::string output;
};

CommandRun run_flexmold(const std::string& arguments, const fs::path& dir) {
  const fs::path log = dir / "log.txt";
  const std::string command = std::string(FLEXCAST_BUILD_DIR) + "/planner/flexmold " + arguments +
                              " > " + log.string() + " 2>&1";
  const int status = std::system(command.c_str());
  std::ifstream in(log);
  std::stringstream text;
  text << in.rdbuf();
  return {WEXITSTATUS(status), text.str()};
}

class MoldgenCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("flexmold_moldgen_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    // The mesh file is in metres (the seed's unit); the layout records the scale to mm.
    IndexedMesh mesh_m = testing::make_icosphere(0.010, 2);
    write_mesh(mesh_m, dir_ / "sphere.obj");
    IndexedMesh mesh_mm = read_mesh(dir_ / "sphere.obj").mesh;
    scale_in_place(mesh_mm, 1000.0);
    const auto path = testing::edge_path(mesh_mm, testing::extreme_vertex(mesh_mm, 0, false),
                                         testing::extreme_vertex(mesh_mm, 0, true));
    CutLayout layout = testing::make_layout(mesh_mm, {path});
    layout.scale_to_mm = 1000.0;
    write_cut_layout(layout, dir_ / "cut_layout.json");
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(MoldgenCommand, WritesStl3mfAndSummaryAndPrintsTheCastVolume) {
  const CommandRun r = run_flexmold(
      "moldgen " + (dir_ / "cut_layout.json").string() + " " + (dir_ / "sphere.obj").string() +
          " -o " + (dir_ / "flexmold.stl").string() + " --voxel-mm 0.4 --directions 200",
      dir_);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("cast volume:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("voxel 0.400 mm"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(dir_ / "flexmold.stl"));
  EXPECT_TRUE(fs::exists(dir_ / "flexmold.3mf"));
  const MoldSummary s = read_mold_summary(dir_ / "flexmold.json");
  EXPECT_TRUE(s.openings.front().pour);
  EXPECT_GT(s.cast_volume_ml, s.cavity_volume_ml);
  EXPECT_NEAR(s.cavity_volume_ml, s.mesh_volume_ml, 0.01 * s.mesh_volume_ml);
  EXPECT_NEAR(s.mesh_volume_ml, 4.05, 0.01) << "the 10 mm icosphere (2 subdivisions) holds 4.05 ml";
  EXPECT_GT(read_mesh(dir_ / "flexmold.stl").mesh.triangles.size(), 1000u);
}

TEST_F(MoldgenCommand, BadOptionsFailWithExitOneAndAClearMessage) {
  const std::string inputs =
      (dir_ / "cut_layout.json").string() + " " + (dir_ / "sphere.obj").string();
  CommandRun r = run_flexmold(
      "moldgen " + inputs + " -o " + (dir_ / "m.stl").string() + " --thickness-mm -2", dir_);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("--thickness-mm must be a positive"), std::string::npos) << r.output;
  write_mesh(testing::make_icosphere(0.011, 2), dir_ / "other.obj");
  r = run_flexmold("moldgen " + (dir_ / "cut_layout.json").string() + " " +
                       (dir_ / "other.obj").string() + " -o " + (dir_ / "m.stl").string(),
                   dir_);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("made for another mesh"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "m.stl"));
  r = run_flexmold("moldgen " + inputs, dir_);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("usage: flexmold moldgen"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace flexcast
