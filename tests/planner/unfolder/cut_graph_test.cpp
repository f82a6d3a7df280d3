// Candidate cuts of a patch layout: one polyline per shared boundary piece, covering every
// patch-boundary edge exactly once.

#include "planner/unfolder/cut_graph.h"

#include <gtest/gtest.h>

#include <map>
#include <numbers>
#include <set>

#include "planner/errors.h"
#include "tests/planner/helpers/test_meshes.h"
#include "tests/planner/unfolder/unfold_layouts.h"

namespace flexcast {
namespace {

TEST(UnfoldCutGraph, TorusGridHasOnePolylinePerSectorBorder) {
  const int ring = 48, tube = 24;
  const IndexedMesh torus = testing::make_torus(40, 12, ring, tube);
  const auto patches = testing::torus_grid_patches(ring, tube, 8, 4);
  const CutGraph graph = build_cut_graph(torus, patches);
  // 8 x 4 sectors, each sharing one border with its ring and one with its tube neighbour.
  EXPECT_EQ(graph.polylines.size(), 64u);
  std::set<std::pair<std::uint32_t, std::uint32_t>> seen;
  for (const CutPolyline& line : graph.polylines) {
    EXPECT_NE(line.patches[0], line.patches[1]);
    EXPECT_EQ(line.vertices.size(), line.edges.size() + 1);
    for (const MeshEdge& e : line.edges)
      EXPECT_TRUE(seen.insert({e[0], e[1]}).second) << "edge twice";
    for (const auto& faces : line.edge_faces) {
      const std::set<std::int32_t> sides = {patches[faces[0]], patches[faces[1]]};
      EXPECT_EQ(sides, (std::set<std::int32_t>{line.patches[0], line.patches[1]}));
    }
  }
  // Every edge between faces of different patches is in exactly one polyline.
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<std::uint32_t>> faces_of_edge;
  for (std::uint32_t f = 0; f < torus.triangles.size(); ++f)
    for (int k = 0; k < 3; ++k)
      faces_of_edge[std::minmax(torus.triangles[f][k], torus.triangles[f][(k + 1) % 3])].push_back(
          f);
  std::size_t boundary = 0;
  for (const auto& [edge, faces] : faces_of_edge)
    boundary += patches[faces[0]] != patches[faces[1]];
  EXPECT_EQ(seen.size(), boundary);
  // Length: 8 tube circles and 4 ring circles of the polygonal torus, within 2 %.
  const double r = 12, R = 40;
  double expected = 8 * 2 * std::numbers::pi * r;
  for (int j = 0; j < 4; ++j)
    expected += 2 * std::numbers::pi * (R + r * std::cos(2 * std::numbers::pi * j / 4));
  EXPECT_NEAR(graph.total_length_mm, expected, 0.02 * expected);
}

TEST(UnfoldCutGraph, RejectsOpenMeshesAndMismatchedLabels) {
  const IndexedMesh box = testing::make_open_box();
  EXPECT_THROW(build_cut_graph(box, std::vector<std::int32_t>(box.triangles.size(), 0)),
               InvalidMesh);
  EXPECT_THROW(build_cut_graph(testing::make_cube(), {0, 1}), InvalidMesh);
}

}  // namespace
}  // namespace flexcast
