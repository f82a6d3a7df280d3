#include "planner/patchgen/patch_topology.h"

#include <gtest/gtest.h>

#include <numeric>
#include <set>

#include "planner/patchgen/face_graph.h"
#include "planner/patchgen/patch_boundaries.h"
#include "planner/patchgen/surface_partition.h"
#include "tests/planner/helpers/test_meshes.h"

namespace flexcast {
namespace {

std::vector<std::int32_t> one_label(const IndexedMesh& m) {
  return std::vector<std::int32_t>(m.triangles.size(), 0);
}

std::vector<std::int32_t> labels_where(const IndexedMesh& m, double z_above) {
  std::vector<std::int32_t> labels(m.triangles.size(), 1);
  for (std::size_t f = 0; f < m.triangles.size(); ++f) {
    const Triangle& t = m.triangles[f];
    if ((m.positions[t[0]] + m.positions[t[1]] + m.positions[t[2]]).z() / 3 > z_above)
      labels[f] = 0;
  }
  return labels;
}

void expect_all_disks(const IndexedMesh& m, const FaceGraph& g,
                      const std::vector<std::int32_t>& labels) {
  const std::size_t n = label_count(labels);
  for (std::int32_t l = 0; l < static_cast<std::int32_t>(n); ++l)
    EXPECT_TRUE(is_topological_disk(m, g, labels, l)) << "patch " << l;
}

TEST(LayoutDisk, RecognisesDisksSpheresAnnuliAndTori) {
  const IndexedMesh sphere = testing::make_icosphere(1.0, 2);
  const FaceGraph g = build_face_graph(sphere);
  EXPECT_FALSE(is_topological_disk(sphere, g, one_label(sphere), 0));         // closed
  EXPECT_TRUE(is_topological_disk(sphere, g, labels_where(sphere, 0.0), 0));  // cap
  // A band around the equator is an annulus.
  std::vector<std::int32_t> band(sphere.triangles.size(), 1);
  for (std::size_t f = 0; f < sphere.triangles.size(); ++f) {
    const Triangle& t = sphere.triangles[f];
    if (std::abs((sphere.positions[t[0]] + sphere.positions[t[1]] + sphere.positions[t[2]]).z() /
                 3) < 0.3)
      band[f] = 0;
  }
  EXPECT_FALSE(is_topological_disk(sphere, g, band, 0));
  const IndexedMesh torus = testing::make_torus(2.0, 0.5, 24, 12);
  EXPECT_FALSE(is_topological_disk(torus, build_face_graph(torus), one_label(torus), 0));
}

TEST(LayoutDisk, SplittingMakesEveryPatchADisk) {
  for (const IndexedMesh& m :
       {testing::make_icosphere(1.0, 2), testing::make_torus(2.0, 0.5, 24, 12)}) {
    const FaceGraph g = build_face_graph(m);
    std::vector<std::int32_t> labels = one_label(m);
    EXPECT_GT(split_into_disks_in_place(m, g, labels), 0u);
    expect_all_disks(m, g, labels);
    for (std::int32_t l : labels) EXPECT_GE(l, 0);
  }
}

TEST(LayoutPartition, VsaAndVoronoiLabelEveryFaceWithConnectedRegions) {
  const IndexedMesh torus = testing::make_torus(2.0, 0.7, 48, 24);
  const FaceGraph g = build_face_graph(torus);
  for (int method = 0; method < 2; ++method) {
    SurfacePartitionOptions o;
    o.regions = 20;
    const SurfacePartition p = method ? partition_voronoi(torus, g, o) : partition_vsa(torus, g, o);
    EXPECT_EQ(p.regions, 20u);
    ASSERT_EQ(p.region_of_face.size(), torus.triangles.size());
    std::vector<std::size_t> sizes(p.regions, 0);
    for (std::int32_t l : p.region_of_face) {
      ASSERT_GE(l, 0);
      ++sizes[l];
    }
    for (std::size_t s : sizes) EXPECT_GT(s, 0u);
    // Lloyd / VSA iterations should not make things worse than no iteration.
    SurfacePartitionOptions none = o;
    none.iterations = 0;
    const SurfacePartition q =
        method ? partition_voronoi(torus, g, none) : partition_vsa(torus, g, none);
    EXPECT_LE(p.distortion, q.distortion * 1.0001);
  }
}

TEST(LayoutMerge, CubeTrianglesMergeIntoItsSixFaces) {
  const IndexedMesh cube = testing::make_cube(10.0);
  const FaceGraph g = build_face_graph(cube);
  std::vector<std::int32_t> labels(cube.triangles.size());
  std::iota(labels.begin(), labels.end(), 0);
  EXPECT_EQ(merge_similar_patches_in_place(cube, g, labels), 6u);
  EXPECT_EQ(label_count(labels), 6u);
  expect_all_disks(cube, g, labels);
  // Each cube edge is one boundary polyline of 10 mm between two faces.
  const std::vector<PatchBoundary> b = patch_boundaries(cube, g, labels);
  ASSERT_EQ(b.size(), 12u);
  std::set<std::pair<int, int>> pairs;
  for (const PatchBoundary& e : b) {
    EXPECT_NEAR(e.length_mm, 10.0, 1e-12);
    EXPECT_FALSE(e.closed);
    EXPECT_LT(e.patches[0], e.patches[1]);
    pairs.insert({e.patches[0], e.patches[1]});
  }
  EXPECT_EQ(pairs.size(), 12u);
}

TEST(LayoutBoundaries, CapAndRestShareOneClosedLoop) {
  const IndexedMesh sphere = testing::make_icosphere(1.0, 3);
  const FaceGraph g = build_face_graph(sphere);
  const std::vector<PatchBoundary> b = patch_boundaries(sphere, g, labels_where(sphere, 0.2));
  ASSERT_EQ(b.size(), 1u);
  EXPECT_TRUE(b[0].closed);
  EXPECT_EQ(b[0].vertices.front(), b[0].vertices.back());
  // Roughly the circle at z ≈ 0.2 (a zig-zag along edges is a little longer).
  EXPECT_GT(b[0].length_mm, 2 * 3.14159 * std::sqrt(1 - 0.3 * 0.3));
  EXPECT_LT(b[0].length_mm, 1.5 * 2 * 3.14159);
}

}  // namespace
}  // namespace flexcast
