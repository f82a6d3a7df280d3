// The OpenMesh-backed adapter keeps indices and adjacency of the IndexedMesh it was built from.

#include "planner/mesh/surface_mesh.h"

#include <gtest/gtest.h>

#include "planner/errors.h"
#include "tests/planner/helpers/test_meshes.h"

namespace flexcast {
namespace {

TEST(SurfaceMesh, CubeAdjacency) {
  const IndexedMesh cube = testing::make_cube(2.0);
  const SurfaceMesh mesh(cube);
  EXPECT_EQ(mesh.vertex_count(), 8u);
  EXPECT_EQ(mesh.face_count(), 12u);
  EXPECT_EQ(mesh.edge_count(), 18u);
  for (std::uint32_t f = 0; f < 12; ++f) EXPECT_EQ(mesh.face_neighbours(f).size(), 3u);
  const Eigen::Vector3d n = mesh.vertex_normal(7);  // corner (2,2,2): normal points outward
  EXPECT_GT(n.x(), 0.3);
  EXPECT_GT(n.y(), 0.3);
  EXPECT_GT(n.z(), 0.3);
  const IndexedMesh back = mesh.to_indexed();
  EXPECT_EQ(back.positions, cube.positions);
  for (std::size_t f = 0; f < cube.triangles.size(); ++f) {
    // Same cyclic order, possibly starting at another corner.
    const Triangle a = cube.triangles[f], b = back.triangles[f];
    const bool same =
        (a == b) || (a == Triangle{b[1], b[2], b[0]}) || (a == Triangle{b[2], b[0], b[1]});
    EXPECT_TRUE(same) << "face " << f;
  }
}

TEST(SurfaceMesh, OpenMeshHasBoundary) {
  const SurfaceMesh mesh(testing::make_open_box());
  EXPECT_TRUE(mesh.is_boundary_vertex(7));
  EXPECT_FALSE(mesh.is_boundary_vertex(0));
}

TEST(SurfaceMesh, NonManifoldInputIsRejectedWithTheFace) {
  try {
    SurfaceMesh mesh(testing::make_non_manifold_edge());
    FAIL() << "expected InvalidMesh";
  } catch (const InvalidMesh& e) {
    EXPECT_NE(std::string(e.what()).find("face 12"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace flexcast
