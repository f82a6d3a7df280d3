// `flexmold plan` as a technician runs it: every file of the job folder, a report, a second run
// that does nothing, a change that reruns only what depends on it, and a bad mesh that stops at
// the check and leaves no later output.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "planner/io/mesh_reader.h"
#include "planner/io/mesh_writer.h"
#include "tests/planner/helpers/test_meshes.h"
#include "tests/planner/helpers/tool_runner.h"

namespace flexcast {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

/// Volume enclosed by a closed, outward mesh in millimetres, by the divergence theorem, in ml.
double polyhedron_volume_ml(const IndexedMesh& mesh_mm) {
  double six_volume_mm3 = 0;
  for (const auto& t : mesh_mm.triangles)
    six_volume_mm3 +=
        mesh_mm.positions[t[0]].dot(mesh_mm.positions[t[1]].cross(mesh_mm.positions[t[2]]));
  return six_volume_mm3 / 6.0 / 1000.0;
}

class PlanCommandTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("flexcast_plan_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  testing::ToolRun flexmold(const std::string& args) { return testing::run_flexmold(args, dir_); }
  static std::string slurp(const std::filesystem::path& p) { return testing::slurp(p); }
  std::filesystem::path dir_;
};

TEST_F(PlanCommandTest, MakesTheWholeJobFolderAndResumes) {
  const auto mesh = dir_ / "ball.obj";
  const IndexedMesh ball = testing::make_icosphere(30, 2);
  write_mesh(ball, mesh);
  const auto job = dir_ / "job";
  const std::string args =
      "plan " + mesh.string() + " --units mm -o " + job.string() + " --voxel-mm 1.0";
  const testing::ToolRun first = flexmold(args);
  ASSERT_EQ(first.exit_code, 0) << first.out << first.err;
  for (const char* name :
       {"patches.ply", "cut_layout.json", "flexmold.stl", "support.stl", "support.gcode",
        "recipe.json", "report.html", "check.json", "cut_layout_history.csv"})
    EXPECT_TRUE(std::filesystem::exists(job / name)) << name;
  const nlohmann::json recipe = nlohmann::json::parse(slurp(job / "recipe.json"));
  for (const char* key :
       {"cavity_volume_ml", "pour_volume_ml", "resin", "part_a_ml", "part_b_ml", "part_a_g",
        "part_b_g", "pot_life_s", "demold_s", "tilt", "orientation_up", "pour_hole_mm", "vents_mm"})
    EXPECT_TRUE(recipe.contains(key)) << key;
  // The cavity is the polyhedron itself (not the sphere it approximates): MoldGen measures it on
  // its distance field, within 1 % of the polyhedron's own volume by the divergence theorem.
  EXPECT_NEAR(recipe["cavity_volume_ml"].get<double>(), polyhedron_volume_ml(ball),
              0.01 * polyhedron_volume_ml(ball));
  // Issue 17: the layout went on verified on another discretisation, and feasible.
  const nlohmann::json layout = nlohmann::json::parse(slurp(job / "cut_layout.json"));
  EXPECT_TRUE(layout.at("verified").get<bool>());
  EXPECT_TRUE(layout.at("feasible").get<bool>());
  EXPECT_LE(layout.at("verified_max_stretch").get<double>(),
            layout.at("max_stretch_limit").get<double>());
  EXPECT_EQ(layout.at("verified_edge_mm").get<double>(), 2.0);
  const std::string report = slurp(job / "report.html");
  EXPECT_THAT(report, HasSubstr("Maximum stretch verified on a 2.0 mm remesh"));
  for (const char* section :
       {"1. Input mesh", "2. Cut layout", "3. Mold", "4. Support", "5. Casting recipe"})
    EXPECT_THAT(report, HasSubstr(section));
  // Issue 18: what a print shop and a printer ask, read from the files themselves.
  const std::size_t mold_triangles = read_mesh(job / "flexmold.stl").mesh.triangles.size();
  EXPECT_THAT(report,
              HasSubstr("<th>Mold triangles</th><td>" + std::to_string(mold_triangles) + "</td>"));
  for (const char* fact : {"Mold file size", "TPU volume (mold)",
                           "Estimated print time (PrusaSlicer)", "Filament (PLA)", "G-code size"})
    EXPECT_THAT(report, HasSubstr(fact));

  // Issue 24: the end of plan lists the files with their sizes and the folder's total, and the
  // unfold stage shows its progress instead of a silent minute.
  EXPECT_THAT(first.out, HasSubstr("flexmold.stl"));
  EXPECT_THAT(first.out,
              ::testing::ContainsRegex("flexmold.stl +[0-9.]+ [KM]?B, [0-9]+ triangles"));
  EXPECT_THAT(first.out, HasSubstr("the whole folder: "));
  EXPECT_THAT(first.err, HasSubstr("unfold ["));

  // Resuming does not depend on how the folder is spelled, nor on --threads (same result).
  const std::string respelled = "plan " + mesh.string() + " --units mm -o " +
                                (dir_ / "job" / ".." / "job").string() +
                                " --voxel-mm 1.0 --threads 1";
  const testing::ToolRun second = flexmold(respelled);
  ASSERT_EQ(second.exit_code, 0) << second.err;
  for (const char* stage : {"check", "patchgen", "unfold", "moldgen", "supportgen", "recipe"})
    EXPECT_THAT(second.out,
                HasSubstr(std::string(stage) + std::string(10 - std::string(stage).size(), ' ') +
                          " up to date"))
        << stage;

  // Another resin changes only the recipe.
  const testing::ToolRun third = flexmold(args + " --resin 'USG Hydro-Stone gypsum cement'");
  ASSERT_EQ(third.exit_code, 0) << third.err;
  EXPECT_THAT(third.out, HasSubstr("moldgen    up to date"));
  EXPECT_THAT(third.out, HasSubstr("recipe     done"));
  EXPECT_THAT(slurp(job / "recipe.json"), HasSubstr("Hydro-Stone"));
}

// Issue 21: MoldGen refused the layout of real scans as "made for another mesh" when a vertex
// crossed a 1 um rounding boundary between the mesh it read and the 9-digit patches.ply the
// Unfolder read, or through the scale plan passed as 10-digit text. Inputs in every format and
// unit, at a size whose scale factor is not a round number, get through MoldGen.
TEST_F(PlanCommandTest, GetsThroughMoldGenInEveryFormatAndUnitAtAnOddSize) {
  struct Case {
    const char* file;
    const char* units;
    double mm_per_unit;
  };
  for (const Case& c :
       {Case{"ball.stl", "m", 1000.0}, Case{"ball.obj", "cm", 10.0}, Case{"ball.ply", "mm", 1.0}}) {
    SCOPED_TRACE(c.file);
    IndexedMesh ball = testing::make_icosphere(31.7 / c.mm_per_unit, 2);
    const auto mesh = dir_ / c.file;
    write_mesh(ball, mesh);
    const auto job = dir_ / (std::string("job_") + c.units);
    const testing::ToolRun run = flexmold("plan " + mesh.string() + " --units " + c.units +
                                          " --size-mm 57.31 --voxel-mm 1.0 -o " + job.string());
    ASSERT_EQ(run.exit_code, 0) << run.out << run.err;
    EXPECT_THAT(run.out, Not(HasSubstr("made for another mesh")));
    EXPECT_TRUE(std::filesystem::exists(job / "flexmold.stl"));
    const nlohmann::json layout = nlohmann::json::parse(slurp(job / "cut_layout.json"));
    const IndexedMesh as_read = read_mesh(mesh).mesh;  // STL holds floats
    Eigen::Vector3d low = as_read.positions[0], high = as_read.positions[0];
    for (const Eigen::Vector3d& p : as_read.positions)
      low = low.cwiseMin(p), high = high.cwiseMax(p);
    EXPECT_EQ(layout["mesh"]["scale_to_mm"].get<double>(), 57.31 / (high - low).maxCoeff())
        << "the scale the Unfolder recorded is the one patchgen used, to the last digit";
  }
}

// Issue 24: mistakes found before the first stage cost nothing and leave nothing behind.
TEST_F(PlanCommandTest, RefusesBeforeTheFirstStage) {
  const auto mesh = dir_ / "ball.obj";
  write_mesh(testing::make_icosphere(30, 1), mesh);
  const std::string ball = "plan " + mesh.string() + " --units mm -o ";

  // A folder with someone else's files is not overwritten.
  const auto busy = dir_ / "papers";
  std::filesystem::create_directories(busy);
  std::ofstream(busy / "report.html") << "my own report";
  testing::ToolRun run = flexmold(ball + busy.string());
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_THAT(run.err, HasSubstr("is not a job folder of flexmold plan"));
  EXPECT_THAT(run.err, HasSubstr("--force"));
  EXPECT_EQ(slurp(busy / "report.html"), "my own report");
  EXPECT_FALSE(std::filesystem::exists(busy / "check.json"));

  // A file, or a place that cannot hold a folder, is an I/O error naming the path.
  run = flexmold(ball + mesh.string());
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_THAT(run.err, HasSubstr("names a file, not a folder"));
  run = flexmold(ball + "/proc/flexcast_job");
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_THAT(run.err, HasSubstr("/proc/flexcast_job: cannot create the job folder"));
  EXPECT_THAT(run.err, Not(HasSubstr("internal error")));

  // A missing input does not create the output folder.
  run = flexmold("plan " + (dir_ / "missing.obj").string() + " --units mm -o " +
                 (dir_ / "job_missing").string());
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_FALSE(std::filesystem::exists(dir_ / "job_missing"));

  // An unknown resin fails now, not at stage 6 after the whole plan.
  run = flexmold(ball + (dir_ / "job_resin").string() + " --resin Foo");
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_THAT(run.err, HasSubstr("unknown resin 'Foo'"));
  EXPECT_FALSE(std::filesystem::exists(dir_ / "job_resin" / "check.json"));
  run = flexmold(ball + (dir_ / "job_threads").string() + " --threads 1.5");
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_THAT(run.err, HasSubstr("--threads must be a whole number"));
}

// Issue 24: a 120 mm scan saved in millimetres is not planned as a 120 m mold.
TEST_F(PlanCommandTest, StopsWhenTheMetreDefaultGivesAnUnlikelySize) {
  const auto mesh = dir_ / "scan.obj";
  write_mesh(testing::make_icosphere(60, 1), mesh);  // 120 across: millimetres, read as metres
  const testing::ToolRun run = flexmold("plan " + mesh.string() + " -o " + (dir_ / "job").string());
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_THAT(run.err, HasSubstr("read in metres (the default)"));
  EXPECT_THAT(run.err, HasSubstr("--units mm"));
  EXPECT_THAT(run.err, HasSubstr("flexmold plan " + mesh.string() + " -o " +
                                 (dir_ / "job").string() + " --units mm"));
  EXPECT_FALSE(std::filesystem::exists(dir_ / "job"));
}

// Issue 17: a layout that is not removable stops the plan at the unfold stage with exit 3, a
// message naming the piece, its stretch and the limit, and no mold; the stage is not stamped,
// so the next run resumes at it.
TEST_F(PlanCommandTest, ALayoutOverTheLimitStopsThePlanAtUnfoldWithExitThree) {
  const auto mesh = dir_ / "ball.obj";
  write_mesh(testing::make_icosphere(30, 2), mesh);
  const auto job = dir_ / "job";
  const std::string args =
      "plan " + mesh.string() + " --units mm -o " + job.string() + " --max-stretch 1.0001";
  const testing::ToolRun run = flexmold(args);
  EXPECT_EQ(run.exit_code, 3) << run.out << run.err;
  EXPECT_THAT(run.err,
              ::testing::ContainsRegex("stage unfold: not removable \\(exit 3\\): piece 0 "
                                       "(stretches to [0-9.]+|does not come off the cast)"));
  EXPECT_THAT(run.err, HasSubstr("(limit 1.0001)"));
  const nlohmann::json layout = nlohmann::json::parse(slurp(job / "cut_layout.json"));
  EXPECT_FALSE(layout.at("feasible").get<bool>());
  EXPECT_FALSE(layout.at("infeasible_pieces").empty());
  EXPECT_FALSE(std::filesystem::exists(job / "flexmold.stl"));
  EXPECT_TRUE(std::filesystem::exists(job / ".stamps" / "patchgen"));
  EXPECT_FALSE(std::filesystem::exists(job / ".stamps" / "unfold"));
  const testing::ToolRun again = flexmold(args);
  EXPECT_EQ(again.exit_code, 3);
  EXPECT_THAT(again.out, HasSubstr("patchgen   up to date"));
  EXPECT_THAT(again.out, HasSubstr("unfold     running"));
}

TEST_F(PlanCommandTest, InvalidMeshStopsAtTheCheck) {
  const auto mesh = dir_ / "box.obj";
  write_mesh(testing::make_open_box(), mesh);
  const testing::ToolRun run =
      flexmold("plan " + mesh.string() + " --units cm -o " + (dir_ / "job").string());
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_THAT(run.err, HasSubstr("stage check failed"));
  EXPECT_TRUE(std::filesystem::exists(dir_ / "job" / "check.json"));
  EXPECT_FALSE(std::filesystem::exists(dir_ / "job" / "patches.ply"));
  EXPECT_FALSE(std::filesystem::exists(dir_ / "job" / ".stamps" / "check"));
}

}  // namespace
}  // namespace flexcast
