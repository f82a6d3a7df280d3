// The decimated stand-in for large layouts: decimation keeps every patch a disk and every
// junction in place (or merges two that are closer than the edge length), proxy cuts match the
// full layout's, results lift back onto the full mesh, and `flexmold unfold --sim-edge-mm` runs
// the real simulation on the proxy.

#include "planner/unfolder/simulation_proxy.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "planner/errors.h"
#include "planner/io/cut_layout.h"
#include "planner/mesh/labelled_decimation.h"
#include "planner/mesh/surface_mesh.h"
#include "planner/patchgen/face_graph.h"
#include "planner/patchgen/patch_boundaries.h"
#include "planner/patchgen/patch_ply.h"
#include "tests/planner/helpers/test_meshes.h"
#include "tests/planner/helpers/tool_runner.h"
#include "tests/planner/unfolder/unfold_layouts.h"

namespace flexcast {
namespace {

double volume(const IndexedMesh& m) {
  double v = 0;
  for (const Triangle& t : m.triangles)
    v += m.positions[t[0]].dot(m.positions[t[1]].cross(m.positions[t[2]])) / 6;
  return v;
}

std::map<std::uint32_t, std::set<std::int32_t>> labels_at_vertices(
    const IndexedMesh& m, const std::vector<std::int32_t>& labels) {
  std::map<std::uint32_t, std::set<std::int32_t>> out;
  for (std::uint32_t f = 0; f < m.triangles.size(); ++f)
    for (std::uint32_t v : m.triangles[f]) out[v].insert(labels[f]);
  return out;
}

struct DenseSphere {
  IndexedMesh mesh = testing::make_icosphere(40, 5);  // 20,480 faces
  std::vector<std::int32_t> patches = testing::direction_patches(mesh, 12);
  CutGraph graph = build_cut_graph(mesh, patches);
};

TEST(SimulationProxy, DecimationKeepsPatchesJunctionsAndTheShape) {
  DenseSphere s;
  const LabelledDecimation d = decimate_keeping_labels(s.mesh, s.patches, 2000);
  EXPECT_LE(d.mesh.triangles.size(), 2200u);
  EXPECT_GE(d.mesh.triangles.size(), 1000u);
  ASSERT_EQ(d.labels.size(), d.mesh.triangles.size());
  ASSERT_EQ(d.source_vertex.size(), d.mesh.positions.size());
  EXPECT_NO_THROW(SurfaceMesh{d.mesh});  // still manifold and consistently oriented
  EXPECT_NEAR(volume(d.mesh) / volume(s.mesh), 1.0, 0.02);
  // Every coarse vertex keeps the labels it had in the full mesh; junctions are all still there.
  const auto full = labels_at_vertices(s.mesh, s.patches);
  const auto coarse = labels_at_vertices(d.mesh, d.labels);
  std::size_t full_junctions = 0, coarse_junctions = 0;
  for (const auto& [v, l] : full) full_junctions += l.size() >= 3;
  for (const auto& [v, l] : coarse) {
    EXPECT_EQ(l, full.at(d.source_vertex[v])) << "coarse vertex " << v;
    coarse_junctions += l.size() >= 3;
  }
  EXPECT_EQ(coarse_junctions, full_junctions);
  EXPECT_THROW(decimate_keeping_labels(s.mesh, {0, 1}, 100), InvalidMesh);
}

double median_edge_mm(const IndexedMesh& m) {
  std::vector<double> lengths;
  for (const Triangle& t : m.triangles)
    for (int k = 0; k < 3; ++k)
      lengths.push_back((m.positions[t[k]] - m.positions[t[(k + 1) % 3]]).norm());
  std::nth_element(lengths.begin(), lengths.begin() + lengths.size() / 2, lengths.end());
  return lengths[lengths.size() / 2];
}

TEST(SimulationProxy, AMinimumEdgeCollapsesOnlyShorterEdges) {
  DenseSphere s;  // edges of about 1.3 mm
  const double edge_mm = median_edge_mm(s.mesh);
  // Below the shortest of the mesh's own edges nothing collapses; at 3 edges it coarsens to that
  // scale.
  EXPECT_EQ(decimate_keeping_labels(s.mesh, s.patches, 0, 0.5 * edge_mm).mesh.triangles.size(),
            s.mesh.triangles.size());
  const LabelledDecimation d = decimate_keeping_labels(s.mesh, s.patches, 0, 3 * edge_mm);
  EXPECT_LT(d.mesh.triangles.size(), s.mesh.triangles.size() / 4);
  EXPECT_GE(median_edge_mm(d.mesh), 3 * edge_mm);
  EXPECT_NEAR(volume(d.mesh) / volume(s.mesh), 1.0, 0.03);
  std::string why_not;
  EXPECT_TRUE(make_simulation_proxy(s.mesh, s.patches, s.graph, 0, why_not, 3 * edge_mm))
      << why_not;
}

TEST(SimulationProxy, CutsMatchOneToOneAndResultsLiftToTheFullMesh) {
  DenseSphere s;
  std::string why_not;
  const std::optional<SimulationProxy> proxy =
      make_simulation_proxy(s.mesh, s.patches, s.graph, 2000, why_not);
  ASSERT_TRUE(proxy) << why_not;
  ASSERT_EQ(proxy->graph.polylines.size(), s.graph.polylines.size());
  std::set<std::uint32_t> matched(proxy->full_polyline.begin(), proxy->full_polyline.end());
  EXPECT_EQ(matched.size(), s.graph.polylines.size());
  for (std::size_t k = 0; k < proxy->graph.polylines.size(); ++k) {
    const CutPolyline& coarse = proxy->graph.polylines[k];
    const CutPolyline& full = s.graph.polylines[proxy->full_polyline[k]];
    EXPECT_EQ(coarse.patches, full.patches);
    // Coarse borders keep a subset of the full border's vertices, ends included: no longer.
    EXPECT_LE(coarse.length_mm, full.length_mm + 1e-9) << "polyline " << k;
    EXPECT_GT(coarse.length_mm, 0.5 * full.length_mm) << "polyline " << k;
    if (full.vertices.front() != full.vertices.back()) {
      const std::set<std::uint32_t> ends{full.vertices.front(), full.vertices.back()};
      EXPECT_EQ(ends, (std::set<std::uint32_t>{proxy->source_vertex[coarse.vertices.front()],
                                               proxy->source_vertex[coarse.vertices.back()]}));
    }
  }
  for (std::size_t f = 0; f < s.mesh.triangles.size(); ++f)
    ASSERT_EQ(proxy->patch_of_face[proxy->proxy_face_of_face[f]], s.patches[f]) << "face " << f;

  // A result on the proxy (here: patches 0 and 1 merged, one cut removed) lifts faithfully.
  UnfoldResult on_proxy;
  for (std::uint32_t k = 1; k < proxy->graph.polylines.size(); ++k)
    on_proxy.kept_polylines.push_back(k);
  on_proxy.piece_of_face.resize(proxy->mesh.triangles.size());
  on_proxy.face_max_stretch.resize(proxy->mesh.triangles.size());
  for (std::size_t f = 0; f < proxy->mesh.triangles.size(); ++f) {
    on_proxy.piece_of_face[f] = proxy->patch_of_face[f];
    on_proxy.face_max_stretch[f] = 1.0 + 0.01 * proxy->patch_of_face[f];
  }
  const UnfoldResult lifted = lift_to_full_layout(*proxy, s.graph, on_proxy);
  ASSERT_EQ(lifted.kept_polylines.size(), s.graph.polylines.size() - 1);
  EXPECT_EQ(std::count(lifted.kept_polylines.begin(), lifted.kept_polylines.end(),
                       proxy->full_polyline[0]),
            0);
  double length = 0;
  for (std::uint32_t k : lifted.kept_polylines) length += s.graph.polylines[k].length_mm;
  EXPECT_DOUBLE_EQ(lifted.total_cut_length_mm, length);
  EXPECT_DOUBLE_EQ(lifted.initial_cut_length_mm, s.graph.total_length_mm);
  for (std::size_t f = 0; f < s.mesh.triangles.size(); ++f) {
    ASSERT_EQ(lifted.piece_of_face[f], s.patches[f]);
    ASSERT_DOUBLE_EQ(lifted.face_max_stretch[f], 1.0 + 0.01 * s.patches[f]);
  }
}

TEST(SimulationProxy, JunctionsCloserThanTheEdgeLengthMergeAndTheirCutStaysWhereItSeparatesPieces) {
  const IndexedMesh mesh = testing::make_icosphere(40, 5);  // edges of about 1.3 mm
  const std::vector<std::int32_t> patches = testing::close_junction_patches(mesh, false);
  const CutGraph graph = build_cut_graph(mesh, patches);
  const std::uint32_t short_cut = testing::polyline_between(graph, {1, 3});
  ASSERT_LT(short_cut, graph.polylines.size());
  ASSERT_LT(graph.polylines[short_cut].length_mm, 4.0);
  EXPECT_TRUE(decimate_keeping_labels(mesh, patches, 0, 4.0)
                  .merged_junctions.empty());  // merging is opt-in
  std::string why_not;
  const std::optional<SimulationProxy> kept =
      make_simulation_proxy(mesh, patches, graph, 0, why_not, 4.0);
  ASSERT_TRUE(kept) << why_not;
  EXPECT_EQ(kept->merged_junctions, 0u);
  EXPECT_TRUE(kept->vanished_polylines.empty());

  const std::optional<SimulationProxy> proxy =
      make_simulation_proxy(mesh, patches, graph, 0, why_not, 4.0, true);
  ASSERT_TRUE(proxy) << why_not;
  EXPECT_EQ(proxy->merged_junctions, 1u);
  EXPECT_EQ(proxy->vanished_polylines, std::vector<std::uint32_t>{short_cut});
  ASSERT_EQ(proxy->graph.polylines.size(), graph.polylines.size() - 1);
  for (std::size_t k = 0; k < proxy->graph.polylines.size(); ++k)
    EXPECT_EQ(proxy->graph.polylines[k].patches, graph.polylines[proxy->full_polyline[k]].patches);
  std::size_t four_patch_points = 0;
  for (const auto& [v, labels] : labels_at_vertices(proxy->mesh, proxy->patch_of_face))
    four_patch_points += labels == std::set<std::int32_t>{0, 1, 2, 3};
  EXPECT_EQ(four_patch_points, 1u);  // the two junctions became one point

  // The vanished cut is kept while patches 1 and 3 are apart, and closed once they share a piece.
  UnfoldResult on_proxy;
  for (std::uint32_t k = 0; k < proxy->graph.polylines.size(); ++k)
    on_proxy.kept_polylines.push_back(k);
  on_proxy.piece_of_face = proxy->patch_of_face;
  on_proxy.face_max_stretch.assign(proxy->mesh.triangles.size(), 1.0);
  const UnfoldResult apart = lift_to_full_layout(*proxy, graph, on_proxy);
  EXPECT_EQ(apart.kept_polylines.size(), graph.polylines.size());
  EXPECT_NEAR(apart.total_cut_length_mm, graph.total_length_mm, 1e-9);
  for (std::int32_t& piece : on_proxy.piece_of_face)
    if (piece == 3) piece = 1;
  const UnfoldResult together = lift_to_full_layout(*proxy, graph, on_proxy);
  EXPECT_EQ(std::count(together.kept_polylines.begin(), together.kept_polylines.end(), short_cut),
            0);
  EXPECT_NEAR(together.total_cut_length_mm,
              graph.total_length_mm - graph.polylines[short_cut].length_mm, 1e-9);
}

TEST(SimulationProxy, TwoJunctionsDoNotMergeWhereAPatchWouldPinch) {
  // The same geometry, but patch 0 on both sides: the merged point would meet patch 0 twice.
  const IndexedMesh mesh = testing::make_icosphere(40, 5);
  const auto merges = [&](bool pinch) {
    return decimate_keeping_labels(mesh, testing::close_junction_patches(mesh, pinch), 0, 4.0, true)
        .merged_junctions;
  };
  EXPECT_EQ(merges(false).size(), 1u);
  EXPECT_TRUE(merges(true).empty());
}

TEST(SimulationProxy, UnfoldCommandSimulatesTheProxyAndWritesTheFullLayout) {
  struct {
    IndexedMesh mesh =
        testing::make_icosphere(40, 4);  // 5,120 faces of 2.6 mm edges, simulated at 6 mm
    std::vector<std::int32_t> patches = testing::direction_patches(mesh, 8);
    CutGraph graph = build_cut_graph(mesh, patches);
  } s;
  const std::filesystem::path dir =
      std::filesystem::path(::testing::TempDir()) / "flexcast_proxy_cli";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  write_patch_ply(s.mesh, s.patches, patch_boundaries(s.mesh, build_face_graph(s.mesh), s.patches),
                  dir / "patches.ply");
  const testing::ToolRun run = testing::run_flexmold(
      "unfold " + (dir / "patches.ply").string() + " -o " + (dir / "cut_layout.json").string() +
          " --sim-edge-mm 6 --json --verify-edge-mm 0",  // the copy is tested here, not the
                                                         // verification
      dir);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json summary = nlohmann::json::parse(run.out);
  EXPECT_LE(summary["simulated_faces"].get<std::size_t>(), 5120u / 4);
  EXPECT_EQ(summary["initial_cuts"].get<std::size_t>(), s.graph.polylines.size());
  EXPECT_EQ(summary["pieces"].get<std::size_t>(), 1u);  // a sphere opens in one piece
  EXPECT_LE(summary["gentle_rescues"].get<std::size_t>(),
            summary["gentle_evaluations"].get<std::size_t>());
  const CutLayout layout = read_cut_layout(dir / "cut_layout.json");
  EXPECT_EQ(layout.piece_pull.size(), 1u);  // the pull that frees the one piece
  EXPECT_EQ(summary["piece_pull"], nlohmann::json(layout.piece_pull));
  ASSERT_EQ(layout.piece_of_face.size(), s.mesh.triangles.size());
  EXPECT_EQ(layout.mesh.faces, s.mesh.triangles.size());
  EXPECT_LT(layout.total_cut_length_mm, s.graph.total_length_mm);
  for (const Cut& cut : layout.cuts)  // cuts run along the full mesh's own vertices
    for (std::size_t i = 0; i < cut.vertices.size(); ++i)
      ASSERT_LT((cut.points_mm[i] - s.mesh.positions[cut.vertices[i]]).norm(), 1e-6);
  EXPECT_EQ(testing::run_flexmold("unfold " + (dir / "patches.ply").string() + " -o " +
                                      (dir / "x.json").string() + " --sim-edge-mm -3",
                                  dir)
                .exit_code,
            1);
  // Below any real stretch every patch and merge fails for good: each gets the gentle try,
  // unless --no-gentle-pull (and the layout is not removable: exit 3, issue 17).
  const std::string too_low = "unfold " + (dir / "patches.ply").string() + " -o " +
                              (dir / "y.json").string() +
                              " --sim-edge-mm 6 --json --max-stretch 1.0001";
  const testing::ToolRun both_pulls = testing::run_flexmold(too_low, dir);
  ASSERT_EQ(both_pulls.exit_code, 3) << both_pulls.err;
  // At least the 8 initial patches.
  EXPECT_GE(nlohmann::json::parse(both_pulls.out)["gentle_evaluations"].get<std::size_t>(), 8u);
  const testing::ToolRun standard_only = testing::run_flexmold(too_low + " --no-gentle-pull", dir);
  ASSERT_EQ(standard_only.exit_code, 3) << standard_only.err;
  EXPECT_EQ(nlohmann::json::parse(standard_only.out)["gentle_evaluations"].get<std::size_t>(), 0u);
}

}  // namespace
}  // namespace flexcast
