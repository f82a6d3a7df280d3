// Extraction simulation benchmarks (Google Benchmark; run by hand, never by ctest):
//   build/bench/planner/extraction/simulation_bench
// - BM_ExtractionEvaluation/D: one evaluation of a ~2,000-vertex piece (a geodesic disk of faces
//   around the face farthest along +x, -x, +y, -y, +z, -z for D = 0..5)
//   on the armadillo cast (29K triangles, scaled to 150 mm) from ../shared/meshes, or on a
//   20K-triangle icosphere when that folder is absent. Target: < 0.5 s on one core.
// - BM_IterationVsVertices: time of one projective-dynamics local/global iteration (with its share
//   of the step's contact queries and stretch measurement) against the piece's vertex count (a
//   hemisphere cap remeshed finer and finer on a sphere cast).

#include <benchmark/benchmark.h>

#include <time.h>
#include <algorithm>
#include <cmath>

#include <chrono>
#include <filesystem>
#include <map>
#include <memory>

#include "planner/extraction/extraction_cast.h"
#include "planner/extraction/extraction_simulation.h"
#include "planner/extraction/mold_piece.h"
#include "planner/io/mesh_reader.h"
#include "planner/patchgen/face_graph.h"
#include "planner/units.h"
#include "tests/planner/helpers/test_meshes.h"

namespace {

using namespace flexcast;

double thread_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

struct Scene {
  IndexedMesh cast_mesh;
  std::unique_ptr<ExtractionCast> cast;
  IndexedMesh piece;
  std::string name;
};

// Seed direction of the piece: the face farthest along ±x, ±y, ±z (0..5).
const Scene& evaluation_scene(int direction) {
  static std::map<int, Scene> scenes;
  auto found = scenes.find(direction);
  if (found != scenes.end()) return found->second;
  Scene& scene = scenes[direction];
  scene = [direction] {
    Scene s;
    const std::filesystem::path armadillo =
        std::filesystem::path(FLEXCAST_SOURCE_DIR) / ".." / "shared" / "meshes" / "armadillo.obj";
    if (std::filesystem::exists(armadillo)) {
      ReadMeshResult read = read_mesh(armadillo);
      convert_to_mm_in_place(read.mesh, LengthUnit::kAuto, 150);
      s.cast_mesh = std::move(read.mesh);
      s.name = "armadillo";
    } else {
      s.cast_mesh = testing::make_icosphere(60, 5);
      s.name = "icosphere";
    }
    s.cast = std::make_unique<ExtractionCast>(s.cast_mesh);
    // A geodesic disk of faces around the face with the highest y (the back) of ~2,000 vertices.
    const FaceGraph graph = build_face_graph(s.cast_mesh);
    const Eigen::Vector3d axis =
        (direction % 2 ? -1.0 : 1.0) * Eigen::Vector3d::Unit(direction / 2);
    std::uint32_t seed = 0;
    for (std::uint32_t f = 0; f < graph.centroid.size(); ++f)
      if (graph.centroid[f].dot(axis) > graph.centroid[seed].dot(axis)) seed = f;
    s.name += std::string(" piece at ") + (direction % 2 ? "-" : "+") + "xyz"[direction / 2];
    const DualDistanceResult d = dual_distance(graph, {seed});
    std::vector<std::uint32_t> order(graph.centroid.size());
    for (std::uint32_t f = 0; f < order.size(); ++f) order[f] = f;
    std::sort(order.begin(), order.end(),
              [&](auto a, auto b) { return d.distance_mm[a] < d.distance_mm[b]; });
    std::size_t count = 3900;
    MoldPiece piece;
    do {
      piece = make_mold_piece(s.cast_mesh,
                              std::vector<std::uint32_t>(order.begin(), order.begin() + count));
      count += 50;
    } while (piece.mesh.positions.size() < 2000);
    s.piece = std::move(piece.mesh);
    return s;
  }();
  return scene;
}

void BM_ExtractionEvaluation(benchmark::State& state) {
  const Scene& s = evaluation_scene(static_cast<int>(state.range(0)));
  ExtractionOptions o;
  o.iterations_per_step = static_cast<int>(state.range(1));
  ExtractionResult r;
  for (auto _ : state) {
    r = simulate_extraction(*s.cast, s.piece, o);
    benchmark::DoNotOptimize(r.max_principal_stretch);
  }
  state.SetLabel(s.name + " " + extraction_status_name(r.status));
  state.counters["cast_triangles"] = static_cast<double>(s.cast_mesh.triangles.size());
  state.counters["piece_vertices"] = static_cast<double>(s.piece.positions.size());
  state.counters["steps"] = r.steps;
  state.counters["max_stretch"] = r.max_principal_stretch;
  state.counters["ms_per_step"] =
      benchmark::Counter(r.steps, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
// {piece direction 0..5, local/global iterations per step: 10 (default) or 6 (faster, coarser)}
BENCHMARK(BM_ExtractionEvaluation)
    ->ArgsProduct({{0, 1, 2, 3, 4, 5}, {10, 6}})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

void BM_IterationVsVertices(benchmark::State& state) {
  static const IndexedMesh sphere = testing::make_icosphere(50, 3);
  static const ExtractionCast cast(sphere);
  IndexedMesh cap;
  std::vector<std::uint32_t> faces;
  for (std::uint32_t f = 0; f < sphere.triangles.size(); ++f) {
    const Triangle& t = sphere.triangles[f];
    if ((sphere.positions[t[0]] + sphere.positions[t[1]] + sphere.positions[t[2]]).z() > 0)
      faces.push_back(f);
  }
  cap = make_mold_piece(sphere, faces).mesh;
  // Thread CPU time (the machine may be shared). Setup (remesh, geodesics, factorisation) is
  // excluded: the time of a 10-step run is taken from that of a 30-step run, leaving 20 steps of 10
  // local/global iterations each.
  ExtractionOptions o;
  o.target_edge_mm = static_cast<double>(state.range(0)) / 10.0;
  o.iterations_per_step = 10;
  ExtractionResult r;
  double per_iteration_us = 0;
  for (auto _ : state) {
    double seconds[2];
    for (int k = 0; k < 2; ++k) {
      o.max_steps = k ? 30 : 10;
      const double start = thread_cpu_seconds();
      r = simulate_extraction(cast, cap, o);
      seconds[k] = thread_cpu_seconds() - start;
    }
    per_iteration_us = (seconds[1] - seconds[0]) / (20.0 * o.iterations_per_step) * 1e6;
  }
  state.counters["vertices"] = static_cast<double>(r.simulation_mesh.positions.size());
  state.counters["us_per_iteration"] = per_iteration_us;
}
// target edge in tenths of a mm: 8 mm ... 1 mm on a 50 mm sphere
BENCHMARK(BM_IterationVsVertices)
    ->Arg(80)
    ->Arg(40)
    ->Arg(28)
    ->Arg(20)
    ->Arg(14)
    ->Arg(10)
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
