// Issue 17, feasibility is a gate: a layout over the limit gives exit 3 from `unfold` (and is still
// written, marked infeasible, with the offending pieces), MoldGen refuses a layout that is marked
// infeasible or whose recorded stretch is over its limit unless --accept-infeasible (and then says
// so in flexmold.json), and the gate's keys survive a round trip.

#include "planner/unfolder/feasibility_gate.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>

#include "planner/io/cut_layout.h"
#include "planner/io/mesh_writer.h"
#include "planner/patchgen/face_graph.h"
#include "planner/patchgen/patch_boundaries.h"
#include "planner/patchgen/patch_ply.h"
#include "planner/text_format.h"
#include "tests/planner/helpers/test_meshes.h"
#include "tests/planner/helpers/tool_runner.h"
#include "tests/planner/unfolder/unfold_layouts.h"

namespace flexcast {
namespace {

using ::testing::HasSubstr;

constexpr double kStuck = std::numeric_limits<double>::infinity();

TEST(FeasibilityGate, NamesEveryPieceOverTheLimitWithItsStretch) {
  const std::vector<InfeasiblePiece> bad =
      find_infeasible_pieces({1.2, 1.62, kStuck, 1.5}, 1.5, "on the 4 mm copy");
  ASSERT_EQ(bad.size(), 2u);  // 1.5 itself is within the limit
  EXPECT_EQ(bad[0].piece, 1u);
  EXPECT_EQ(bad[0].reason, "stretches to 1.62 on the 4 mm copy");
  EXPECT_EQ(bad[1].piece, 2u);
  EXPECT_EQ(bad[1].reason, "does not come off the cast on the 4 mm copy");
  CutLayout layout;
  layout.max_stretch = 1.2;
  layout.max_stretch_limit = 1.5;
  EXPECT_TRUE(layout_refusals(layout).empty());
  layout.infeasible_pieces = bad;
  layout.feasible = false;
  EXPECT_EQ(not_removable_message(layout),
            "piece 1 stretches to 1.62 on the 4 mm copy (limit 1.5); piece 2 does not come off the "
            "cast on the 4 mm "
            "copy (limit 1.5)");
  // A recorded stretch over the limit, or a failed verification, is refused even if marked
  // feasible.
  CutLayout over;
  over.max_stretch = 1.7;
  over.max_stretch_limit = 1.5;
  EXPECT_THAT(layout_refusals(over),
              ::testing::ElementsAre(HasSubstr("recorded stretch 1.7 is over its limit 1.5")));
  over.max_stretch = 1.3;
  over.verified = true;
  over.verified_max_stretch = kStuck;
  EXPECT_THAT(layout_refusals(over), ::testing::ElementsAre(HasSubstr("verified stretch inf")));
}

class GateCommandTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char name[] = "/tmp/flexcast_gate_XXXXXX";
    ASSERT_NE(::mkdtemp(name), nullptr);
    dir_ = name;
    mesh_ = testing::make_icosphere(30, 3);
    const std::vector<std::int32_t> patches = testing::direction_patches(mesh_, 8);
    write_patch_ply(mesh_, patches, patch_boundaries(mesh_, build_face_graph(mesh_), patches),
                    dir_ / "patches.ply");
    write_mesh(mesh_, dir_ / "ball.obj");
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  testing::ToolRun flexmold(const std::string& args) { return testing::run_flexmold(args, dir_); }
  std::string unfold(const std::string& out, const std::string& extra) {
    return "unfold " + (dir_ / "patches.ply").string() + " -o " + (dir_ / out).string() +
           " --mesh " + (dir_ / "ball.obj").string() + " --sim-edge-mm 0 --quiet " + extra;
  }
  std::filesystem::path dir_;
  IndexedMesh mesh_;
};

TEST_F(GateCommandTest, UnfoldOverTheLimitExitsThreeAndStillWritesTheLayoutMarkedInfeasible) {
  // No patch of a ball comes off with 0.01 % stretch: every piece is over the limit.
  const testing::ToolRun run = flexmold(unfold("cut_layout.json", "--max-stretch 1.0001"));
  EXPECT_EQ(run.exit_code, 3) << run.err;
  EXPECT_THAT(run.err, HasSubstr("not removable: piece 0 "));
  EXPECT_THAT(run.err, HasSubstr("(limit 1.0001)"));
  ASSERT_TRUE(std::filesystem::exists(dir_ / "cut_layout.json"));
  const CutLayout layout = read_cut_layout(dir_ / "cut_layout.json");
  EXPECT_FALSE(layout.feasible);
  EXPECT_EQ(layout.pieces, 8u);
  ASSERT_EQ(layout.infeasible_pieces.size(), 8u);
  ASSERT_EQ(layout.piece_max_stretch.size(), 8u);
  for (const InfeasiblePiece& p : layout.infeasible_pieces) {
    EXPECT_GT(p.stretch, 1.0001) << "piece " << p.piece;
    EXPECT_EQ(p.stretch, layout.piece_max_stretch[p.piece]);
  }
  // MoldGen refuses it (exit 3) before it reads the mesh, naming the piece and the limit.
  const testing::ToolRun mold =
      flexmold("moldgen " + (dir_ / "cut_layout.json").string() + " " +
               (dir_ / "ball.obj").string() + " -o " + (dir_ / "m.stl").string());
  EXPECT_EQ(mold.exit_code, 3);
  EXPECT_THAT(mold.err, HasSubstr("not removable: piece 0 "));
  EXPECT_THAT(mold.err, HasSubstr("--accept-infeasible"));
  EXPECT_FALSE(std::filesystem::exists(dir_ / "m.stl"));
}

TEST_F(GateCommandTest, MoldGenRefusesALayoutMadeInfeasibleByHandUnlessAccepted) {
  // PatchGen's layout as a cut layout (every patch a piece; unchecked, so feasible), made
  // infeasible by hand below.
  const std::filesystem::path good = dir_ / "cut_layout.json";
  const testing::ToolRun run =
      flexmold("patchgen " + (dir_ / "ball.obj").string() + " --units mm --patches 4 " +
               "--no-removability --cuts " + good.string() + " -o " + (dir_ / "p.ply").string());
  ASSERT_EQ(run.exit_code, 0) << run.err;
  nlohmann::json doc = nlohmann::json::parse(testing::slurp(good));
  EXPECT_TRUE(doc.at("feasible").get<bool>());
  EXPECT_TRUE(doc.at("infeasible_pieces").empty());
  const double limit = doc.at("max_stretch_limit").get<double>();

  // A recorded stretch over its limit, with the layout still claiming to be feasible.
  doc["max_stretch"] = limit + 0.5;
  const std::filesystem::path over = dir_ / "over_layout.json";
  std::ofstream(over) << doc.dump();
  const std::string args = "moldgen " + over.string() + " " + (dir_ / "ball.obj").string() +
                           " --voxel-mm 1.0 --no-3mf -o " + (dir_ / "mold.stl").string();
  testing::ToolRun mold = flexmold(args);
  EXPECT_EQ(mold.exit_code, 3) << mold.err;
  EXPECT_THAT(mold.err, HasSubstr("recorded stretch " + format_number(limit + 0.5, 6) +
                                  " is over its limit " + format_number(limit, 6)));
  EXPECT_FALSE(std::filesystem::exists(dir_ / "mold.stl"));

  // Accepted anyway: the mold is built and flexmold.json says why it should not have been.
  mold = flexmold(args + " --accept-infeasible");
  ASSERT_EQ(mold.exit_code, 0) << mold.out << mold.err;
  EXPECT_THAT(mold.out, HasSubstr("warning: building a mold from a layout that is not removable"));
  const nlohmann::json summary = nlohmann::json::parse(testing::slurp(dir_ / "mold.json"));
  EXPECT_TRUE(summary.value("accepted_infeasible", false));
  EXPECT_THAT(summary.at("infeasible_reasons").dump(), HasSubstr("recorded stretch"));
  EXPECT_TRUE(summary.contains("cast_volume_ml"));  // the rest of the summary is intact

  // Marked infeasible by hand, piece by piece.
  doc["max_stretch"] = 1.0;
  doc["feasible"] = false;
  doc["infeasible_pieces"] = {
      {{"piece", 0}, {"stretch", nullptr}, {"reason", "does not come off the cast"}}};
  std::ofstream(over) << doc.dump();
  mold = flexmold(args);
  EXPECT_EQ(mold.exit_code, 3) << mold.err;
  EXPECT_THAT(mold.err, HasSubstr("piece 0 does not come off the cast (limit " +
                                  format_number(limit, 6) + ")"));
}

TEST(FeasibilityGate, TheGateKeysSurviveARoundTripWithPiecesThatStayOn) {
  char name[] = "/tmp/flexcast_gate_io_XXXXXX";
  ASSERT_NE(::mkdtemp(name), nullptr);
  const std::filesystem::path dir = name;
  CutLayout layout;
  layout.mesh = mesh_fingerprint(testing::make_cube(10));
  layout.pieces = 2;
  layout.max_stretch = kStuck;
  layout.max_stretch_limit = 1.5;
  layout.feasible = false;
  layout.infeasible_pieces = {{1, kStuck, "does not come off the cast"}};
  layout.piece_max_stretch = {1.3, kStuck};
  layout.verified = true;
  layout.verified_max_stretch = 1.45;
  layout.verified_edge_mm = 2;
  layout.piece_verified_stretch = {1.45, 1.2};
  layout.restored_cuts = 3;
  layout.tortuosity = 1.13;
  write_cut_layout(layout, dir / "l.json");
  const CutLayout back = read_cut_layout(dir / "l.json");
  std::filesystem::remove_all(dir);
  EXPECT_EQ(back.max_stretch, kStuck);
  EXPECT_FALSE(back.feasible);
  ASSERT_EQ(back.infeasible_pieces.size(), 1u);
  EXPECT_EQ(back.infeasible_pieces[0].piece, 1u);
  EXPECT_EQ(back.infeasible_pieces[0].stretch, kStuck);
  EXPECT_EQ(back.piece_max_stretch, layout.piece_max_stretch);
  EXPECT_TRUE(back.verified);
  EXPECT_EQ(back.verified_max_stretch, 1.45);
  EXPECT_EQ(back.verified_edge_mm, 2);
  EXPECT_EQ(back.piece_verified_stretch, layout.piece_verified_stretch);
  EXPECT_EQ(back.restored_cuts, 3u);
  EXPECT_EQ(back.tortuosity, 1.13);
}

TEST(FeasibilityGate, TortuosityOfAStaircaseAndOfAStraightCut) {
  Cut straight, stairs, short_cut;
  for (int i = 0; i <= 40; ++i) straight.points_mm.emplace_back(i, 0, 0);
  for (int i = 0; i < 40; ++i) {  // 1 mm steps: right, up, right, up ... along the diagonal
    stairs.points_mm.emplace_back(i, i, 0);
    stairs.points_mm.emplace_back(i + 1, i, 0);
  }
  stairs.points_mm.emplace_back(40, 40, 0);
  for (int i = 0; i <= 8; ++i)
    short_cut.points_mm.emplace_back(i, 0.5 * (i % 2), 0);  // zigzag, 8 mm long
  EXPECT_NEAR(cut_tortuosity({straight}), 1.0, 1e-12);
  // 80 mm of steps; every 5 mm of them (3 steps one way, 2 the other) spans a chord of sqrt(13) mm.
  const double stairs_tortuosity = 80 / (16 * std::sqrt(13.0));
  EXPECT_NEAR(cut_tortuosity({stairs}), stairs_tortuosity, 1e-9);
  EXPECT_EQ(cut_tortuosity({short_cut}), 0.0);  // only cuts over 10 mm count
  // Weighted by length: 40 mm at 1 and 80 mm of stairs.
  EXPECT_NEAR(cut_tortuosity({straight, stairs, short_cut}),
              (40 * 1.0 + 80 * stairs_tortuosity) / 120, 1e-9);
}

}  // namespace
}  // namespace flexcast
