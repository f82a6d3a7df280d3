// cut_layout.json round-trips and malformed files are rejected with the key that is wrong.

#include "planner/io/cut_layout.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>

#include "planner/errors.h"
#include "tests/helpers/scratch_dir.h"
#include "tests/planner/helpers/test_meshes.h"

namespace flexcast {
namespace {

TEST(CutLayout, RoundTripsAndFingerprintsTheMesh) {
  const IndexedMesh sphere = testing::make_icosphere(50, 2);
  CutLayout layout;
  layout.mesh_file = "sphere.obj";
  layout.mesh = mesh_fingerprint(sphere);
  Cut cut;
  cut.patches = {0, 1};
  cut.vertices = {0, 11, 5};
  for (std::uint32_t v : cut.vertices) cut.points_mm.push_back(sphere.positions[v]);
  cut.length_mm = 42;
  layout.cuts.push_back(cut);
  layout.total_cut_length_mm = 42;
  layout.pieces = 1;
  layout.piece_of_face.assign(sphere.triangles.size(), 0);
  layout.initial_patches = 2;
  layout.max_stretch = 1.1;
  layout.max_stretch_limit = 1.5;
  const testing::ScratchDir dir;
  const auto path = dir / "cut_layout.json";
  write_cut_layout(layout, path);
  const CutLayout back = read_cut_layout(path);
  EXPECT_TRUE(same_mesh(back.mesh, layout.mesh));
  EXPECT_EQ(back.mesh.position_sketch_mm,
            layout.mesh.position_sketch_mm);  // JSON keeps every digit
  ASSERT_EQ(back.cuts.size(), 1u);
  EXPECT_EQ(back.cuts[0].vertices, cut.vertices);
  EXPECT_EQ(back.piece_of_face.size(), sphere.triangles.size());
  EXPECT_DOUBLE_EQ(back.max_stretch_limit, 1.5);

  IndexedMesh moved = sphere;
  moved.positions[3].x() += 0.01;
  EXPECT_FALSE(same_mesh(mesh_fingerprint(moved), layout.mesh));

  std::ofstream(path) << R"({"format": "flexcast.cut_layout/1", "mesh": {"file": "x"}})";
  EXPECT_THROW(read_cut_layout(path), InvalidMesh);
  std::ofstream(path) << "{ not json";
  try {
    read_cut_layout(path);
    FAIL();
  } catch (const InvalidMesh& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("not valid JSON at byte"));
  }
  std::filesystem::remove(path);
  EXPECT_THROW(read_cut_layout(path), IoError);
}

// Rounds every coordinate to `digits` significant digits, as a text file with that precision does.
IndexedMesh rounded(IndexedMesh mesh, int digits) {
  for (Eigen::Vector3d& p : mesh.positions)
    for (int k = 0; k < 3; ++k) {
      char buf[40];
      std::snprintf(buf, sizeof buf, "%.*g", digits, p[k]);
      p[k] = std::strtod(buf, nullptr);
    }
  return mesh;
}

// Issue 21: a 163,842-vertex mesh, its positions rounded as a 9-digit patches.ply did and scaled by
// a factor carried as 10-digit text, is still the same mesh; the fingerprint used to hash the
// positions rounded to 1 um, and a vertex near a rounding boundary flipped the hash.
TEST(MeshFingerprint, SurvivesTextRoundTripsOfALargeMeshAtAnOddScale) {
  IndexedMesh metres = testing::make_icosphere(0.0613, 7);
  ASSERT_GT(metres.positions.size(), 100000u);
  const double scale = 1000.0 * 120.0 / 122.6;  // --size-mm 120 on a 122.6 mm scan: not round
  IndexedMesh exact = metres;
  scale_in_place(exact, scale);
  const MeshFingerprint moldgen_side = mesh_fingerprint(exact);

  IndexedMesh via_text = metres;
  char scale_text[32];
  std::snprintf(scale_text, sizeof scale_text, "%.10g", scale);
  scale_in_place(via_text, std::strtod(scale_text, nullptr));
  EXPECT_TRUE(same_mesh(mesh_fingerprint(rounded(via_text, 9)), moldgen_side));
  EXPECT_TRUE(same_mesh(mesh_fingerprint(rounded(exact, 17)), moldgen_side));
}

TEST(MeshFingerprint, RefusesAnotherMeshOrAnotherScale) {
  const IndexedMesh mesh = testing::make_icosphere(60, 5);
  const MeshFingerprint f = mesh_fingerprint(mesh);
  IndexedMesh other_scale = mesh;
  scale_in_place(other_scale, 1.0001);
  EXPECT_FALSE(same_mesh(mesh_fingerprint(other_scale), f));
  IndexedMesh one_vertex = mesh;  // one vertex of 10,242 moved by 2 um
  one_vertex.positions[5000] += Eigen::Vector3d(0.002, 0, 0);
  EXPECT_FALSE(same_mesh(mesh_fingerprint(one_vertex), f));
  IndexedMesh shifted = mesh;  // the whole mesh moved by 1 um
  for (Eigen::Vector3d& p : shifted.positions) p.z() += 0.001;
  EXPECT_FALSE(same_mesh(mesh_fingerprint(shifted), f));
  IndexedMesh flipped = mesh;  // same positions, other triangles
  std::swap(flipped.triangles[10][0], flipped.triangles[10][1]);
  EXPECT_FALSE(same_mesh(mesh_fingerprint(flipped), f));
  EXPECT_FALSE(same_mesh(mesh_fingerprint(testing::make_icosphere(60, 4)), f));
}

TEST(CutLayout, PiecePullRoundTripsAndABadOneIsNamed) {
  const IndexedMesh sphere = testing::make_icosphere(50, 1);
  CutLayout layout;
  layout.mesh_file = "sphere.obj";
  layout.mesh = mesh_fingerprint(sphere);
  layout.pieces = 2;
  layout.piece_of_face.assign(sphere.triangles.size(), 0);
  layout.piece_of_face.back() = 1;
  layout.piece_pull = {"standard", "gentle"};
  const testing::ScratchDir dir;
  const auto path = dir / "piece_pull.json";
  write_cut_layout(layout, path);
  EXPECT_EQ(read_cut_layout(path).piece_pull, layout.piece_pull);

  layout.piece_pull = {"gentle"};  // one entry for two pieces
  write_cut_layout(layout, path);
  EXPECT_THAT([&] { read_cut_layout(path); },
              ::testing::ThrowsMessage<InvalidMesh>(
                  ::testing::HasSubstr("piece_pull has 1 entries for 2 pieces")));
  layout.piece_pull = {"standard", "yank"};
  write_cut_layout(layout, path);
  EXPECT_THAT([&] { read_cut_layout(path); }, ::testing::ThrowsMessage<InvalidMesh>(
                                                  ::testing::HasSubstr("piece_pull holds 'yank'")));
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace flexcast
