// PatchGen on every mesh of ../shared/meshes scaled to 150 mm (Google Benchmark, one iteration
// each; run by hand, never by ctest):  build/bench/planner/patchgen/layout_bench
// Target: the armadillo (29K triangles) under 10 s. Counters: patches, patches not removable on
// their own (not extracted or above the 1.2 stretch limit), the worst patch stretch.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "planner/io/mesh_reader.h"
#include "planner/patchgen/patchgen.h"
#include "planner/units.h"

namespace {

using namespace flexcast;

std::vector<std::filesystem::path> shared_meshes() {
  std::vector<std::filesystem::path> out;
  const std::filesystem::path dir =
      std::filesystem::path(FLEXCAST_SOURCE_DIR) / ".." / "shared" / "meshes";
  if (!std::filesystem::exists(dir)) return out;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    const std::string ext = entry.path().extension().string();
    if (ext == ".obj" || ext == ".off" || ext == ".ply" || ext == ".stl")
      out.push_back(entry.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

void BM_PatchGen(benchmark::State& state, std::filesystem::path path, PatchLayoutMethod method) {
  ReadMeshResult read = read_mesh(path);
  convert_to_mm_in_place(read.mesh, LengthUnit::kAuto, 150);
  PatchGenOptions options;
  options.method = method;
  PatchGenResult r;
  for (auto _ : state) r = run_patchgen(read.mesh, options);
  state.counters["faces"] = static_cast<double>(read.mesh.triangles.size());
  state.counters["patches"] = static_cast<double>(r.patches);
  state.counters["not_removable"] = static_cast<double>(r.not_removable);
  state.counters["worst_stretch"] = r.worst_stretch;
}

const int registered = [] {
  for (const std::filesystem::path& p : shared_meshes())
    for (PatchLayoutMethod m : {PatchLayoutMethod::kVsa, PatchLayoutMethod::kVoronoi})
      benchmark::RegisterBenchmark(("BM_PatchGen/" + p.filename().string() +
                                    (m == PatchLayoutMethod::kVsa ? "/vsa" : "/voronoi"))
                                       .c_str(),
                                   BM_PatchGen, p, m)
          ->Unit(benchmark::kMillisecond)
          ->Iterations(1)
          ->UseRealTime();
  return 0;
}();

}  // namespace

BENCHMARK_MAIN();
