// Smooth cuts (issue 17, section 3): on a sphere, cuts drawn as staircases of the mesh's edges
// become curves on the surface that are straight at the 5 mm scale; a curve never lies on a third
// patch's faces (and would, were that patch not there); the verification's remesh puts its
// borders on the curves; a layout made of them reads back as written.

#include "planner/unfolder/cut_smoothing.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <set>

#include "planner/mesh/disjoint_sets.h"
#include "planner/mesh/edge_key.h"
#include "planner/repair/closest_triangle.h"
#include "tests/planner/helpers/test_meshes.h"
#include "tests/planner/unfolder/staircase_layout.h"

namespace flexcast {
namespace {

constexpr double kRadiusMm = 20;

Eigen::Vector3d centroid(const IndexedMesh& m, std::size_t f) {
  const Triangle& t = m.triangles[f];
  return (m.positions[t[0]] + m.positions[t[1]] + m.positions[t[2]]) / 3;
}

// Three patches whose borders run across the mesh's edges: a cap (2) over two halves split by a
// tilted plane through the centre (0 and 1). Every border is a staircase with two junctions.
std::vector<std::int32_t> cap_and_halves(const IndexedMesh& m) {
  const Eigen::Vector3d split = Eigen::Vector3d(1, 0.37, 0.21).normalized();
  std::vector<std::int32_t> labels;
  for (std::size_t f = 0; f < m.triangles.size(); ++f) {
    const Eigen::Vector3d c = centroid(m, f);
    labels.push_back(c.z() > 0.6 * kRadiusMm ? 2 : c.dot(split) > 0 ? 1 : 0);
  }
  return labels;
}

std::vector<Cut> as_cuts(const std::vector<std::vector<Eigen::Vector3d>>& polylines) {
  std::vector<Cut> cuts;
  for (const auto& p : polylines) {
    Cut c;
    c.points_mm = p;
    cuts.push_back(c);
  }
  return cuts;
}

TEST(CutSmoothing, StaircasesOnASphereBecomeStraightCurvesOnTheSurface) {
  const IndexedMesh sphere = testing::make_icosphere(kRadiusMm, 5);
  const std::vector<std::int32_t> labels = cap_and_halves(sphere);
  const CutGraph graph = build_cut_graph(sphere, labels);
  ASSERT_EQ(graph.polylines.size(), 3u);
  std::vector<std::vector<Eigen::Vector3d>> staircases, curves;
  const CutSmoothing s = smooth_cut_curves(sphere, labels, graph);
  ASSERT_EQ(s.curves.size(), graph.polylines.size());
  const repair::ClosestTriangleGrid surface(sphere, 1.0);
  for (std::size_t k = 0; k < graph.polylines.size(); ++k) {
    const CutPolyline& line = graph.polylines[k];
    const SmoothCurve& curve = s.curves[k];
    staircases.emplace_back();
    for (std::uint32_t v : line.vertices) staircases.back().push_back(sphere.positions[v]);
    curves.push_back(curve.points_mm);
    EXPECT_EQ(curve.points_mm.front(), sphere.positions[line.vertices.front()]) << "cut " << k;
    EXPECT_EQ(curve.points_mm.back(), sphere.positions[line.vertices.back()]) << "cut " << k;
    for (const Eigen::Vector3d& p : curve.points_mm)
      ASSERT_LE(surface.closest(p, 1.0).distance_mm, 0.05) << "cut " << k << " leaves the surface";
    EXPECT_LT(curve.length_mm, line.length_mm) << "cut " << k;
  }
  const double before = cut_tortuosity(as_cuts(staircases));
  const double after = cut_tortuosity(as_cuts(curves));
  std::printf("sphere staircases: tortuosity %.4f before, %.4f after smoothing\n", before, after);
  EXPECT_GT(before, 1.1);  // they are staircases
  EXPECT_LT(after, 1.02);
}

// A square patch (0) on the sphere with a small patch (2) near one of its corners, one ring of
// faces inside it; the rest of the sphere is patch 1. Smoothing the square's border rounds its
// corners, into where patch 2 lies.
std::vector<std::int32_t> square_with_island(const IndexedMesh& m, bool island) {
  std::vector<std::int32_t> labels;
  for (std::size_t f = 0; f < m.triangles.size(); ++f) {
    const Eigen::Vector3d c = centroid(m, f);
    const double lon = std::atan2(c.y(), c.x()), lat = std::asin(c.z() / c.norm());
    const bool in_square = lon > 0 && lon < 1.2 && lat > 0 && lat < 1.2;
    const bool in_island = lon > 0.06 && lon < 0.25 && lat > 0.06 && lat < 0.25;
    labels.push_back(!in_square ? 1 : island && in_island ? 2 : 0);
  }
  return labels;
}

/// The faces the smoothed border between patches 0 and 1 lies on.
std::set<std::uint32_t> faces_under_square_border(const IndexedMesh& sphere,
                                                  const std::vector<std::int32_t>& labels,
                                                  CutSmoothingOptions o) {
  const CutGraph graph = build_cut_graph(sphere, labels);
  const CutSmoothing s = smooth_cut_curves(sphere, labels, graph, o);
  std::set<std::uint32_t> faces;
  for (const SmoothCurve& c : s.curves)
    if (c.patches == std::array<std::int32_t, 2>{0, 1}) faces.insert(c.face.begin(), c.face.end());
  return faces;
}

TEST(CutSmoothing, ACurveNeverLiesOnAThirdPatch) {
  const IndexedMesh sphere = testing::make_icosphere(kRadiusMm, 5);
  const std::vector<std::int32_t> with = square_with_island(sphere, true);
  const CutGraph graph = build_cut_graph(sphere, with);
  ASSERT_EQ(graph.polylines.size(), 2u);  // the island touches only the square: two loops
  CutSmoothingOptions o;
  o.iterations = 400;  // round the corners well past the island's ring
  const std::set<std::uint32_t> island_faces = [&] {
    std::set<std::uint32_t> out;
    for (std::uint32_t f = 0; f < with.size(); ++f)
      if (with[f] == 2) out.insert(f);
    return out;
  }();
  for (std::uint32_t f : faces_under_square_border(sphere, with, o)) {
    ASSERT_NE(f, UINT32_MAX) << "a point found no face of its band";
    EXPECT_NE(with[f], 2) << "face " << f << " of the third patch";
  }
  std::size_t over_island = 0;
  for (std::uint32_t f : faces_under_square_border(sphere, square_with_island(sphere, false), o))
    over_island += island_faces.count(f);
  EXPECT_GT(over_island, 0u) << "without the island the curve would not go there: no test";
}

TEST(CutSmoothing, TheVerificationRemeshPutsItsBordersOnTheCurves) {
  const IndexedMesh sphere = testing::make_icosphere(kRadiusMm, 4);
  const std::vector<std::int32_t> labels = cap_and_halves(sphere);
  const CutGraph graph = build_cut_graph(sphere, labels);
  const CutSmoothing s = smooth_cut_curves(sphere, labels, graph);
  const auto onto_sphere = [](const Eigen::Vector3d& p) -> Eigen::Vector3d {
    return kRadiusMm * p.normalized();
  };
  LabelledRemeshOptions o;
  o.target_edge_mm = 2;
  const LabelledRemesh remesh =
      remesh_keeping_labels(sphere, labels, onto_sphere, o, border_projection(s));
  const CutGraph remeshed = build_cut_graph(remesh.mesh, remesh.labels);
  ASSERT_EQ(remeshed.polylines.size(), graph.polylines.size());
  std::vector<std::vector<Eigen::Vector3d>> borders;
  const BorderProjection on_curve = border_projection(s);
  std::size_t on = 0, all = 0;
  double worst_mm = 0;
  for (const CutPolyline& line : remeshed.polylines) {
    borders.emplace_back();
    for (std::uint32_t v : line.vertices) {
      const Eigen::Vector3d& p = remesh.mesh.positions[v];
      borders.back().push_back(p);
      const double off_mm = (on_curve(line.patches[0], line.patches[1], p) - p).norm();
      worst_mm = std::max(worst_mm, off_mm);
      on += off_mm < 0.05, ++all;
    }
  }
  std::printf(
      "remesh borders: %zu of %zu vertices on the curves, worst %.3f mm off, tortuosity %.4f\n", on,
      all, worst_mm, cut_tortuosity(as_cuts(borders)));
  // A move that would make a sliver is held back (labelled_remesh.h): most vertices are on the
  // curves, none is further than half an edge, and the borders are as straight as the curves.
  EXPECT_GE(on, 9 * all / 10);
  EXPECT_LT(worst_mm, 0.5 * o.target_edge_mm);
  EXPECT_LT(cut_tortuosity(as_cuts(borders)), 1.02);
}

// Distance from p to the nearest curve of `cuts`.
double distance_to_cuts(const std::vector<Cut>& cuts, const Eigen::Vector3d& p) {
  double best = std::numeric_limits<double>::max();
  for (const Cut& c : cuts)
    for (std::size_t i = 1; i < c.points_mm.size(); ++i) {
      const Eigen::Vector3d a = c.points_mm[i - 1], e = c.points_mm[i] - a;
      const double s = std::clamp((p - a).dot(e) / std::max(1e-12, e.squaredNorm()), 0.0, 1.0);
      best = std::min(best, (p - a - s * e).norm());
    }
  return best;
}

// The cap's border is a small circle: shortened between its two junctions it leaves its
// staircase. The pieces must follow the curves there and at the junctions: across
// every edge between faces of two pieces a curve runs (within the longer edge of the two faces),
// as across a staircase, and every piece stays one region.
TEST(CutSmoothing, ThePiecesFollowTheCurvesUpToTheirJunctions) {
  const IndexedMesh sphere = testing::make_icosphere(kRadiusMm, 4);
  const std::vector<std::int32_t> labels = cap_and_halves(sphere);
  const CutGraph graph = build_cut_graph(sphere, labels);
  const CutSmoothing s = smooth_cut_curves(sphere, labels, graph);
  auto [layout, kept] = testing::staircase_layout(sphere, labels, graph, 3);
  const std::vector<Cut> staircases = layout.cuts;
  use_smooth_cuts(sphere, s, kept, layout);
  double moved_mm = 0;  // how far the curves left their staircases
  for (const Cut& curve : layout.cuts)
    for (const Eigen::Vector3d& p : curve.points_mm)
      moved_mm = std::max(moved_mm, distance_to_cuts(staircases, p));
  std::map<std::uint64_t, std::uint32_t> first;
  std::size_t borders = 0;
  DisjointSets regions(sphere.triangles.size());  // faces of one piece across their edges
  for (std::uint32_t f = 0; f < sphere.triangles.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      const Triangle& t = sphere.triangles[f];
      const auto [it, added] = first.try_emplace(edge_key(t[k], t[(k + 1) % 3]), f);
      const std::uint32_t g = it->second;
      if (!added && layout.piece_of_face[f] == layout.piece_of_face[g]) regions.unite(f, g);
      if (added || layout.piece_of_face[f] == layout.piece_of_face[g]) continue;
      ++borders;
      double longest = 0;
      for (std::uint32_t h : {f, g})
        for (int j = 0; j < 3; ++j)
          longest = std::max(longest, (sphere.positions[sphere.triangles[h][j]] -
                                       sphere.positions[sphere.triangles[h][(j + 1) % 3]])
                                          .norm());
      const Eigen::Vector3d mid = 0.5 * (sphere.positions[t[k]] + sphere.positions[t[(k + 1) % 3]]);
      EXPECT_LE(distance_to_cuts(layout.cuts, mid), longest)
          << "faces " << f << " and " << g << " are in pieces " << layout.piece_of_face[f]
          << " and " << layout.piece_of_face[g] << " with no curve between them, at "
          << mid.transpose();
    }
  EXPECT_GT(borders, 0u);
  std::printf("curves up to %.2f mm off their staircases, %zu edges between pieces\n", moved_mm,
              borders);
  EXPECT_GT(moved_mm, 0.5 * repair::mean_edge_length_mm(sphere))
      << "the curves stayed on their staircases: nothing to follow";
  std::set<std::uint32_t> roots;  // each piece one region
  for (std::uint32_t f = 0; f < sphere.triangles.size(); ++f) roots.insert(regions.find(f));
  EXPECT_EQ(roots.size(), 3u);
}

TEST(CutSmoothing, ALayoutOfSmoothCutsReadsBackAsWritten) {
  const IndexedMesh sphere = testing::make_icosphere(kRadiusMm, 4);
  const std::vector<std::int32_t> labels = cap_and_halves(sphere);
  const CutGraph graph = build_cut_graph(sphere, labels);
  const CutSmoothing s = smooth_cut_curves(sphere, labels, graph);
  auto [layout, kept] = testing::staircase_layout(sphere, labels, graph, 3);
  use_smooth_cuts(sphere, s, kept, layout);
  EXPECT_GT(layout.staircase_tortuosity, 1.1);
  EXPECT_LT(layout.tortuosity, 1.02);
  const std::filesystem::path file =
      std::filesystem::temp_directory_path() / "cut_smoothing_test_layout.json";
  write_cut_layout(layout, file);
  const CutLayout back = read_cut_layout(file);
  std::filesystem::remove(file);
  ASSERT_EQ(back.cuts.size(), layout.cuts.size());
  for (std::size_t i = 0; i < back.cuts.size(); ++i) {
    EXPECT_EQ(back.cuts[i].vertices, layout.cuts[i].vertices);
    EXPECT_EQ(back.cuts[i].staircase_vertices, graph.polylines[i].vertices);
    EXPECT_EQ(back.cuts[i].vertices.front(), graph.polylines[i].vertices.front());
    EXPECT_EQ(back.cuts[i].vertices[1], kNoCutVertex);
  }
  EXPECT_DOUBLE_EQ(back.tortuosity, layout.tortuosity);
  EXPECT_DOUBLE_EQ(back.staircase_tortuosity, layout.staircase_tortuosity);
}

}  // namespace
}  // namespace flexcast
