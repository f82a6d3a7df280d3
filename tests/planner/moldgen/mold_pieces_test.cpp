// The printed mold comes apart into the layout's pieces (issue 23) where a smooth cut runs over a
// part of the object thinner than the curve's step (the fish's forked tail): the curve stays on
// the surface, going round the thin part's rim rather than through it, and the mold comes apart
// there.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "planner/mesh/mesh_components.h"
#include "planner/moldgen/mold_generator.h"
#include "planner/unfolder/cut_graph.h"
#include "planner/unfolder/cut_smoothing.h"
#include "tests/planner/helpers/test_meshes.h"
#include "tests/planner/moldgen/mold_test_support.h"
#include "tests/planner/unfolder/staircase_layout.h"

namespace flexcast {
namespace {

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
  out.mesh = testing::make_grid_box({24, 10, 1}, {24, 10, 2});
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
  auto [layout, kept] = testing::staircase_layout(out.mesh, labels, graph, 3);
  use_smooth_cuts(out.mesh, smoothing, kept, layout);
  out.layout = std::move(layout);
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

// Two smooth meridians 49 degrees of longitude apart (as two of mushroom's cuts meet at 60 mm),
// from pole to antipode, as the smoothing writes them (points inside faces every 0.3 mm, the
// poles mesh vertices): at each pole their sheets meet at 49 degrees. The wedge of TPU between
// them is cut back to where it is two voxels thick; with each leg measured as its first 0.3 mm
// segment, the fill stopped 0.15 mm from the pole and the wedge's tip fell apart into two specks.
TEST(MoldPieces, SmoothCutsMeetingAtASharpAngleLeaveNoSpecks) {
  const double radius_mm = 10, lune = 49 * std::numbers::pi / 180, offset = 0.37;
  const IndexedMesh mesh = testing::make_icosphere(radius_mm, 3);
  const testing::PoleFrame poles = testing::pole_frame(mesh);
  const Eigen::Vector3d &b1 = poles.b1, &b2 = poles.b2;
  CutLayout layout;
  layout.mesh_file = "in-code";
  layout.mesh = mesh_fingerprint(mesh);
  for (std::uint32_t k = 0; k < 2; ++k) {
    Cut cut = testing::smooth_meridian_cut(mesh, poles, radius_mm, offset + k * lune, 0.3);
    cut.id = k;
    cut.patches = {0, 1};
    layout.total_cut_length_mm += cut.length_mm;
    layout.cuts.push_back(cut);
  }
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {  // the lune of the face's centre
    const Eigen::Vector3d c = centroid(mesh, f);
    const double longitude = std::atan2(c.dot(b2), c.dot(b1)) - offset;
    const double turn = std::fmod(longitude + 4 * std::numbers::pi, 2 * std::numbers::pi);
    layout.piece_of_face.push_back(turn < lune ? 1 : 0);
  }
  layout.pieces = 2;
  MoldOptions options;
  options.check = false;
  options.vents.directions = 200;
  options.vents.forced_up = std::cos(offset + std::numbers::pi) * b1 +
                            std::sin(offset + std::numbers::pi) * b2;  // off both cuts
  const MoldResult r = run_moldgen(mesh, layout, options);
  std::size_t count = 0;
  const std::vector<std::uint32_t> label = vertex_components(r.mold_mm, &count);
  std::vector<double> mm3(count, 0.0);
  for (const Triangle& t : r.mold_mm.triangles)
    mm3[label[t[0]]] +=
        r.mold_mm.positions[t[0]].dot(r.mold_mm.positions[t[1]].cross(r.mold_mm.positions[t[2]])) /
        6;
  std::size_t specks = 0;
  for (double v : mm3) specks += v > 0 && v < std::pow(r.cut_gap_mm, 3) ? 1 : 0;
  EXPECT_EQ(specks, 0u) << "of " << count << " mesh components";
  EXPECT_EQ(r.pieces.size(), 2u);
  for (const std::string& failure : r.check_failures) ADD_FAILURE() << failure;
}

}  // namespace
}  // namespace flexcast
