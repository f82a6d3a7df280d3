// The printed mold comes apart into the layout's pieces (issue 23) where a smooth cut runs over a
// part of the object thinner than the curve's step (the fish's forked tail): the curve stays on
// the surface, going round the thin part's rim rather than through it, and the mold comes apart
// there.

#include <gtest/gtest.h>

#include <array>
#include <map>
#include <string>

#include "planner/mesh/mesh_components.h"
#include "planner/moldgen/mold_generator.h"
#include "planner/unfolder/cut_graph.h"
#include "planner/unfolder/cut_smoothing.h"

namespace flexcast {
namespace {

// Closed box from the origin to `size_mm`, every side a grid of `cells` squares (two triangles
// each), outward.
IndexedMesh make_grid_box(const Eigen::Vector3d& size_mm, const Eigen::Vector3i& cells) {
  IndexedMesh mesh;
  std::map<std::array<int, 3>, std::uint32_t> index;
  const auto vertex = [&](const std::array<int, 3>& c) {
    const auto [it, added] = index.emplace(c, static_cast<std::uint32_t>(mesh.positions.size()));
    if (added)
      mesh.positions.push_back(size_mm.cwiseProduct(
          Eigen::Vector3d(c[0], c[1], c[2]).cwiseQuotient(cells.cast<double>())));
    return it->second;
  };
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side <= 1; ++side) {
      const int u = (axis + 1) % 3, w = (axis + 2) % 3;
      for (int i = 0; i < cells[u]; ++i)
        for (int j = 0; j < cells[w]; ++j) {
          const auto at = [&](int a, int b) {
            std::array<int, 3> c{};
            c[axis] = side * cells[axis], c[u] = a, c[w] = b;
            return vertex(c);
          };
          const std::uint32_t v00 = at(i, j), v10 = at(i + 1, j), v01 = at(i, j + 1),
                              v11 = at(i + 1, j + 1);
          if (side == 1) {
            mesh.triangles.push_back({v00, v10, v11});
            mesh.triangles.push_back({v00, v11, v01});
          } else {
            mesh.triangles.push_back({v00, v11, v10});
            mesh.triangles.push_back({v00, v01, v11});
          }
        }
    }
  return mesh;
}

Eigen::Vector3d centroid(const IndexedMesh& m, std::size_t f) {
  const Triangle& t = m.triangles[f];
  return (m.positions[t[0]] + m.positions[t[1]] + m.positions[t[2]]) / 3;
}

// A block 6 mm high (where the pour hole goes) with a plate 0.4 mm thick beyond it, in three
// patches: a tongue at the plate's end wrapped round its rim (top, rim and bottom), the plate
// beside it, and the rest. The three borders meet at two junctions on the plate, one above the
// other, 0.4 mm apart through the plate (closer than the curves' step of about 0.5 mm); every
// border runs from one over a rim and back to the other.
struct ThinTongue {
  IndexedMesh mesh;
  CutLayout layout;
};

ThinTongue thin_tongue() {
  ThinTongue out;
  out.mesh = make_grid_box({24, 10, 1}, {24, 10, 2});
  for (Eigen::Vector3d& p : out.mesh.positions)  // a block 6 mm high, then the plate
    p.z() = (p.x() < 5.5 ? 6.0 : 0.4) * p.z();
  std::vector<std::int32_t> labels;
  for (std::size_t f = 0; f < out.mesh.triangles.size(); ++f) {
    const Eigen::Vector3d c = centroid(out.mesh, f);
    const bool tongue = c.x() > 17 && std::abs(c.y() - 5) < 2.5;
    labels.push_back(tongue ? 1 : c.x() > 15 && c.y() < 5 ? 2 : 0);
  }
  const CutGraph graph = build_cut_graph(out.mesh, labels);
  const CutSmoothing smoothing = smooth_cut_curves(out.mesh, labels, graph);
  CutLayout& layout = out.layout;
  layout.mesh_file = "in-code";
  layout.mesh = mesh_fingerprint(out.mesh);
  layout.piece_of_face = labels;
  layout.pieces = 3;
  std::vector<std::uint32_t> kept;
  for (std::uint32_t k = 0; k < graph.polylines.size(); ++k) {
    Cut cut;
    cut.id = k;
    cut.patches = graph.polylines[k].patches;
    cut.vertices = graph.polylines[k].vertices;
    for (std::uint32_t v : cut.vertices) cut.points_mm.push_back(out.mesh.positions[v]);
    cut.length_mm = graph.polylines[k].length_mm;
    layout.cuts.push_back(cut);
    kept.push_back(k);
  }
  use_smooth_cuts(out.mesh, smoothing, kept, layout);
  return out;
}

// Consecutive points of a curve on the surface lie on faces that share a corner: the curve goes
// over the surface, never through the object.
TEST(MoldPieces, ASmoothCutStaysOnTheSurfaceOfAThinPart) {
  const ThinTongue t = thin_tongue();
  ASSERT_FALSE(t.layout.cuts.empty());
  for (const Cut& cut : t.layout.cuts)
    for (std::size_t i = 1; i < cut.faces.size(); ++i) {
      const Triangle &a = t.mesh.triangles[cut.faces[i - 1]], &b = t.mesh.triangles[cut.faces[i]];
      bool shared = false;
      for (std::uint32_t u : a)
        for (std::uint32_t w : b) shared = shared || u == w;
      EXPECT_TRUE(shared) << "cut " << cut.id << " jumps from face " << cut.faces[i - 1] << " to "
                          << cut.faces[i] << " between " << cut.points_mm[i - 1].transpose()
                          << " and " << cut.points_mm[i].transpose();
    }
}

// The mold of the thin tongue comes apart into the layout's three pieces, each with its volume,
// and MoldGen's own check passes (before the curves went over the surface, the three curves
// ran straight through the plate between the two junctions and the mold was one piece).
TEST(MoldPieces, AThinPartWrappedByACutComesApart) {
  const ThinTongue t = thin_tongue();
  MoldOptions options;
  options.check = false;
  options.vents.directions = 50;
  const MoldResult r = run_moldgen(t.mesh, t.layout, options);
  std::size_t components = 0;
  vertex_components(r.mold_mm, &components);
  EXPECT_EQ(r.pieces.size(), 3u) << components << " mesh components in all";
  for (const PrintedPiece& p : r.pieces) {
    EXPECT_GE(p.piece, 0);
    EXPECT_NEAR(p.volume_ml, p.expected_volume_ml, 0.05 * p.expected_volume_ml)
        << "piece " << p.piece;
  }
  for (const std::string& failure : r.check_failures) ADD_FAILURE() << failure;
}

}  // namespace
}  // namespace flexcast
