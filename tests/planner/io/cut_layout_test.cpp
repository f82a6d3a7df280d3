// cut_layout.json round-trips and malformed files are rejected with the key that is wrong.

#include "io/cut_layout.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "errors.h"
#include "helpers/test_meshes.h"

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
  const auto path = std::filesystem::temp_directory_path() / ("cut_layout_" + std::to_string(::getpid()) + ".json");
  write_cut_layout(layout, path);
  const CutLayout back = read_cut_layout(path);
  EXPECT_EQ(back.mesh, layout.mesh);
  ASSERT_EQ(back.cuts.size(), 1u);
  EXPECT_EQ(back.cuts[0].vertices, cut.vertices);
  EXPECT_EQ(back.piece_of_face.size(), sphere.triangles.size());
  EXPECT_DOUBLE_EQ(back.max_stretch_limit, 1.5);

  IndexedMesh moved = sphere;
  moved.positions[3].x() += 0.01;
  EXPECT_FALSE(mesh_fingerprint(moved) == layout.mesh);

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

TEST(CutLayout, PiecePullRoundTripsAndABadOneIsNamed) {
  const IndexedMesh sphere = testing::make_icosphere(50, 1);
  CutLayout layout;
  layout.mesh_file = "sphere.obj";
  layout.mesh = mesh_fingerprint(sphere);
  layout.pieces = 2;
  layout.piece_of_face.assign(sphere.triangles.size(), 0);
  layout.piece_of_face.back() = 1;
  layout.piece_pull = {"standard", "gentle"};
  const auto path = std::filesystem::temp_directory_path() / ("piece_pull_" + std::to_string(::getpid()) + ".json");
  write_cut_layout(layout, path);
  EXPECT_EQ(read_cut_layout(path).piece_pull, layout.piece_pull);

  layout.piece_pull = {"gentle"};  // one entry for two pieces
  write_cut_layout(layout, path);
  EXPECT_THAT([&] { read_cut_layout(path); },
              ::testing::ThrowsMessage<InvalidMesh>(::testing::HasSubstr("piece_pull has 1 entries for 2 pieces")));
  layout.piece_pull = {"standard", "yank"};
  write_cut_layout(layout, path);
  EXPECT_THAT([&] { read_cut_layout(path); },
              ::testing::ThrowsMessage<InvalidMesh>(::testing::HasSubstr("piece_pull holds 'yank'")));
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace flexcast
