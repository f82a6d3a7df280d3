// MoldGen and SupportGen on a real model scaled to a given size (default: the bunny at 120 mm,
// 0.25 mm voxels, the target: under 60 s and 4 GB). Not a ctest; run by hand:
//   build/bench/planner/moldgen/moldgen_bench [MESH] [SIZE_MM] [VOXEL_MM]
// It builds a cut layout in code (a shortest edge path from the lowest to the highest vertex,
// the kind of cut the Unfolder produces), runs the stages and prints wall time and peak memory.

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "planner/check/mesh_check.h"
#include "planner/io/cut_layout.h"
#include "planner/io/mesh_reader.h"
#include "planner/io/mesh_writer.h"
#include "planner/moldgen/mold_generator.h"
#include "planner/supportgen/support_generator.h"
#include "planner/units.h"
#include "tests/planner/moldgen/mold_test_support.h"

namespace {

using namespace flexcast;

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

}  // namespace

int main(int argc, char** argv) {
  const std::string mesh_path =
      argc > 1 ? argv[1] : std::string(FLEXCAST_SOURCE_DIR) + "/../shared/meshes/bunny.off";
  const double size_mm = argc > 2 ? std::atof(argv[2]) : 120.0;
  const double voxel_mm = argc > 3 ? std::atof(argv[3]) : 0.25;
  try {
    ReadMeshResult read = read_mesh(mesh_path);
    convert_to_mm_in_place(read.mesh, LengthUnit::kAuto, size_mm);
    const IndexedMesh& mesh = read.mesh;
    std::uint32_t lo = 0, hi = 0;
    for (std::uint32_t v = 0; v < mesh.positions.size(); ++v) {
      if (mesh.positions[v].z() < mesh.positions[lo].z()) lo = v;
      if (mesh.positions[v].z() > mesh.positions[hi].z()) hi = v;
    }
    CutLayout layout;
    layout.mesh = mesh_fingerprint(mesh);
    Cut cut;
    cut.vertices = testing::edge_path(mesh, lo, hi);
    for (std::uint32_t v : cut.vertices) cut.points_mm.push_back(mesh.positions[v]);
    layout.cuts.push_back(cut);

    MoldOptions options;
    options.voxel_mm = voxel_mm;
    auto t0 = std::chrono::steady_clock::now();
    const MoldResult mold = run_moldgen(mesh, layout, options);
    const double mold_s = seconds_since(t0);
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    std::printf("moldgen %s at %.0f mm (%zu faces), voxel %.3f mm: %.1f s, peak RSS %.0f MB\n",
                mesh_path.c_str(), size_mm, mesh.triangles.size(), mold.voxel_mm, mold_s,
                usage.ru_maxrss / 1024.0);
    std::printf(
        "  band voxels %zu, mold %zu faces, %zu openings (%zu maxima, worst direction %zu), %zu "
        "pegs, "
        "cut %zu points\n",
        mold.band_voxels, mold.mold_mm.triangles.size(), mold.openings.size(), mold.maxima,
        mold.most_maxima, mold.pegs, cut.points_mm.size());
    std::printf("  cavity %.2f ml vs mesh %.2f ml (%.3f %%), cast %.2f ml\n", mold.cavity_volume_ml,
                mold.mesh_volume_ml, 100 * (mold.cavity_volume_ml / mold.mesh_volume_ml - 1),
                mold.cast_volume_ml);
    t0 = std::chrono::steady_clock::now();
    MeshCheckOptions check_options;
    check_options.find_self_intersections =
        std::getenv("FLEXCAST_BENCH_SELF_INTERSECTIONS") != nullptr;
    const MeshCheckResult check = run_mesh_check(mold.mold_mm, check_options);
    std::printf(
        "  check %.1f s: watertight %d manifold %d outward %d components %zu self-intersections "
        "%s\n",
        seconds_since(t0), check.watertight, check.manifold, check.outward, check.components,
        check_options.find_self_intersections
            ? std::to_string(check.self_intersections).c_str()
            : "(not checked; set FLEXCAST_BENCH_SELF_INTERSECTIONS)");
    SupportOptions support_options;
    support_options.openings = mold.openings;
    t0 = std::chrono::steady_clock::now();
    const SupportResult support = run_supportgen(mold.mold_mm, support_options);
    std::printf("supportgen: %.1f s, %zu faces, %.1f ml\n", seconds_since(t0),
                support.support_mm.triangles.size(), support.volume_ml);
    getrusage(RUSAGE_SELF, &usage);
    std::printf("peak RSS %.0f MB\n", usage.ru_maxrss / 1024.0);
    if (const char* out = std::getenv("FLEXCAST_BENCH_OUT")) {
      write_mesh(mold.mold_mm, std::string(out) + "/flexmold.stl");
      write_mesh(support.support_mm, std::string(out) + "/support.stl");
      std::printf("wrote %s/flexmold.stl and support.stl\n", out);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "moldgen_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
