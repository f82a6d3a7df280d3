// The isotropic remesher that keeps face labels: edges near the target, every vertex on the
// surface, every junction where it was, the same borders between the same labels.

#include "planner/extraction/labelled_remesh.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <set>

#include "planner/errors.h"
#include "tests/planner/helpers/test_meshes.h"

namespace flexcast {
namespace {

/// Patch of every face: the octant of its centre (8 labels on a sphere around the origin).
std::vector<std::int32_t> octant_labels(const IndexedMesh& mesh) {
  std::vector<std::int32_t> labels;
  for (const Triangle& t : mesh.triangles) {
    const Eigen::Vector3d c =
        (mesh.positions[t[0]] + mesh.positions[t[1]] + mesh.positions[t[2]]) / 3.0;
    labels.push_back((c.x() > 0 ? 1 : 0) + (c.y() > 0 ? 2 : 0) + (c.z() > 0 ? 4 : 0));
  }
  return labels;
}

/// Labels around every vertex.
std::vector<std::set<std::int32_t>> labels_at_vertices(const IndexedMesh& mesh,
                                                       const std::vector<std::int32_t>& labels) {
  std::vector<std::set<std::int32_t>> at(mesh.positions.size());
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f)
    for (std::uint32_t v : mesh.triangles[f]) at[v].insert(labels[f]);
  return at;
}

/// Pairs of labels that share an edge.
std::set<std::pair<std::int32_t, std::int32_t>> bordering_labels(
    const IndexedMesh& mesh, const std::vector<std::int32_t>& labels) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::int32_t> first;
  std::set<std::pair<std::int32_t, std::int32_t>> pairs;
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      const auto e = std::minmax(mesh.triangles[f][k], mesh.triangles[f][(k + 1) % 3]);
      const auto [it, fresh] = first.emplace(e, labels[f]);
      if (!fresh && it->second != labels[f]) pairs.insert(std::minmax(it->second, labels[f]));
    }
  return pairs;
}

TEST(SimulationLabelledRemesh, EdgesNearTheTargetOnTheSurfaceWithEveryJunctionAndBorderKept) {
  const double radius = 40;
  const IndexedMesh sphere = testing::make_icosphere(radius, 5);  // 20,480 faces of about 1.3 mm
  const std::vector<std::int32_t> labels = octant_labels(sphere);
  const auto onto_sphere = [radius](const Eigen::Vector3d& p) -> Eigen::Vector3d {
    return radius * p.normalized();
  };
  LabelledRemeshOptions options;
  options.target_edge_mm = 4;
  const LabelledRemesh r = remesh_keeping_labels(sphere, labels, onto_sphere, options);

  // About the sphere's area over that of an equilateral triangle of 4 mm, within 25 %.
  const double expected_faces = 4 * std::numbers::pi * radius * radius / (std::sqrt(3.0) / 4 * 16);
  EXPECT_NEAR(static_cast<double>(r.mesh.triangles.size()), expected_faces, 0.25 * expected_faces);
  double sum = 0;
  std::size_t edges = 0, far_off = 0;
  for (const Triangle& t : r.mesh.triangles)
    for (int k = 0; k < 3; ++k) {
      const double l = (r.mesh.positions[t[k]] - r.mesh.positions[t[(k + 1) % 3]]).norm();
      sum += l;
      ++edges;
      if (l < 0.4 * options.target_edge_mm || l > 1.6 * options.target_edge_mm) ++far_off;
    }
  EXPECT_NEAR(sum / static_cast<double>(edges), options.target_edge_mm,
              0.2 * options.target_edge_mm);
  EXPECT_LT(static_cast<double>(far_off), 0.05 * static_cast<double>(edges));
  for (const Eigen::Vector3d& p : r.mesh.positions) ASSERT_NEAR(p.norm(), radius, 0.05);

  // The same labels border each other, and every junction of the input is a vertex of the
  // remesh at the same place with the same labels around it.
  EXPECT_EQ(bordering_labels(r.mesh, r.labels), bordering_labels(sphere, labels));
  ASSERT_EQ(r.source_vertex.size(), r.mesh.positions.size());
  const auto before = labels_at_vertices(sphere, labels),
             after = labels_at_vertices(r.mesh, r.labels);
  std::set<std::int64_t> junctions_after;
  for (std::size_t v = 0; v < after.size(); ++v)
    if (after[v].size() >= 3) {
      ASSERT_GE(r.source_vertex[v], 0) << "a junction appeared at vertex " << v;
      EXPECT_EQ(after[v], before[static_cast<std::size_t>(r.source_vertex[v])]);
      EXPECT_EQ(r.mesh.positions[v],
                sphere.positions[static_cast<std::size_t>(r.source_vertex[v])]);
      junctions_after.insert(r.source_vertex[v]);
    }
  std::size_t junctions_before = 0;
  for (const auto& set : before) junctions_before += set.size() >= 3;
  EXPECT_EQ(junctions_after.size(), junctions_before);
}

// A cap of a sphere whose border is a staircase of the mesh's edges around the circle z = z0; with
// that circle as the border's curve, every border vertex of the remesh lies on it and no face
// folds over.
constexpr double kRadius = 20, kZ0 = 6;  // the sphere and the height of its cap's border, mm

TEST(SimulationLabelledRemesh, BordersMoveOntoTheirCurves) {
  const IndexedMesh sphere = testing::make_icosphere(kRadius, 4);
  std::vector<std::int32_t> labels;
  for (const Triangle& t : sphere.triangles)
    labels.push_back(
        (sphere.positions[t[0]] + sphere.positions[t[1]] + sphere.positions[t[2]]).z() / 3 > kZ0);
  const auto onto_sphere = [](const Eigen::Vector3d& p) -> Eigen::Vector3d {
    return kRadius * p.normalized();
  };
  const auto onto_circle = [](std::int32_t, std::int32_t,
                              const Eigen::Vector3d& p) -> Eigen::Vector3d {
    const Eigen::Vector2d xy = p.head<2>().normalized() * std::sqrt(kRadius * kRadius - kZ0 * kZ0);
    return Eigen::Vector3d(xy.x(), xy.y(), kZ0);
  };
  LabelledRemeshOptions o;
  o.target_edge_mm = 2;
  const LabelledRemesh staircase = remesh_keeping_labels(sphere, labels, onto_sphere, o);
  const LabelledRemesh r = remesh_keeping_labels(sphere, labels, onto_sphere, o, onto_circle);
  const auto off_circle = [](const LabelledRemesh& m) {
    std::vector<double> off;
    const auto at = labels_at_vertices(m.mesh, m.labels);
    for (std::size_t v = 0; v < at.size(); ++v)
      if (at[v].size() == 2) off.push_back(std::abs(m.mesh.positions[v].z() - kZ0));
    std::sort(off.begin(), off.end());
    return off;
  };
  const std::vector<double> before = off_circle(staircase), after = off_circle(r);
  EXPECT_GT(before.back(), 0.3);  // without the curve the border is a staircase
  // A move that would make a sliver is held back: most border vertices are on the circle, none
  // is further than half an edge.
  EXPECT_LT(after[after.size() * 9 / 10], 0.05);
  EXPECT_LT(after.back(), 0.5 * o.target_edge_mm);
  const auto sharpest_deg = [](const IndexedMesh& m) {
    double sharpest = 180;
    for (const Triangle& t : m.triangles)
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3d u = m.positions[t[(k + 1) % 3]] - m.positions[t[k]],
                              w = m.positions[t[(k + 2) % 3]] - m.positions[t[k]];
        sharpest =
            std::min(sharpest, std::atan2(u.cross(w).norm(), u.dot(w)) * 180 / std::numbers::pi);
      }
    return sharpest;
  };
  EXPECT_GE(sharpest_deg(r.mesh), std::min(20.0, sharpest_deg(staircase.mesh)) - 1e-9);
  for (std::size_t f = 0; f < r.mesh.triangles.size(); ++f) {
    const Triangle& t = r.mesh.triangles[f];
    const Eigen::Vector3d& a = r.mesh.positions[t[0]];
    const Eigen::Vector3d n =
        (r.mesh.positions[t[1]] - a).cross(r.mesh.positions[t[2]] - a).normalized();
    ASSERT_GT(n.dot(a.normalized()), 0.5) << "face " << f << " folds over";
  }
  EXPECT_EQ(bordering_labels(r.mesh, r.labels), bordering_labels(sphere, labels));
}

TEST(SimulationLabelledRemesh, RefusesLabelsThatDoNotMatchTheFaces) {
  const IndexedMesh sphere = testing::make_icosphere(10, 1);
  EXPECT_THROW(remesh_keeping_labels(sphere, {0, 1}, [](const Eigen::Vector3d& p) { return p; }),
               InvalidMesh);
}

}  // namespace
}  // namespace flexcast
