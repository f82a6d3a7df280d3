// Lean mold meshes (issue 18) on a real layout: MoldGen at one mesh tolerance (mm), the mold
// written as binary STL and 3MF, its triangles, file sizes, MoldGen's seconds, whether it is closed
// and manifold, and, given the full-resolution mold (tolerance 0, written earlier by this tool on
// the same layout), the sampled distance both ways.
//   lean_mold_bench CUT_LAYOUT.json MESH TOLERANCE_MM OUT_DIR [FULL_MOLD.stl]
// Exit status 0 when MoldGen's self-check passed, the mold is closed and manifold and (with a
// full mold) both distances are within 0.05 mm; 2 otherwise. bench/planner/moldgen/lean_mold.sh
// runs it on spot at 120 mm.

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "planner/check/mesh_check.h"
#include "planner/errors.h"
#include "planner/io/cut_layout.h"
#include "planner/io/mesh_reader.h"
#include "planner/io/mesh_writer.h"
#include "planner/moldgen/mold_generator.h"
#include "tests/planner/moldgen/mold_test_support.h"

namespace {

using namespace flexcast;

constexpr double kTargetDistanceMm = 0.05;  // issue 18: lean to full and full to lean
constexpr std::size_t kSamples = 2000000;   // area-weighted points, besides corners and centroids

double megabytes(const std::filesystem::path& path) {
  return static_cast<double>(std::filesystem::file_size(path)) / 1e6;
}

// Closed, manifold, outward (components allowed: a mold); prints what run_mesh_check found,
// self-intersecting face pairs included.
bool print_mesh_check(const IndexedMesh& mold) {
  MeshCheckOptions options;
  options.allow_components = true;
  const MeshCheckResult c = run_mesh_check(mold, options);
  std::printf(
      "mesh check: watertight %d, manifold %d (%zu edges, %zu vertices), outward %d, %zu "
      "self-intersecting pairs, %zu degenerate faces\n",
      c.watertight, c.manifold, c.non_manifold_edges, c.non_manifold_vertices, c.outward,
      c.self_intersections, c.degenerate_faces);
  return c.watertight && c.manifold && c.outward;
}

// Both sampled distances between `lean` and the mold in `full_path`, mm.
bool print_distances(const IndexedMesh& lean, const std::filesystem::path& full_path) {
  const IndexedMesh full = read_mesh(full_path).mesh;
  const double reach_mm = 4 * kTargetDistanceMm;
  const double lean_to_full = testing::sampled_distance_mm(lean, full, kSamples, reach_mm);
  const double full_to_lean = testing::sampled_distance_mm(full, lean, kSamples, reach_mm);
  std::printf("full mold %zu faces; lean to full %.4f mm, full to lean %.4f mm (target %.2f)\n",
              full.triangles.size(), lean_to_full, full_to_lean, kTargetDistanceMm);
  return lean_to_full <= kTargetDistanceMm && full_to_lean <= kTargetDistanceMm;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 5) {
    std::fprintf(
        stderr,
        "usage: lean_mold_bench CUT_LAYOUT.json MESH TOLERANCE_MM OUT_DIR [FULL_MOLD.stl]\n");
    return 1;
  }
  try {
    const CutLayout layout = read_cut_layout(argv[1]);
    IndexedMesh mesh = read_mesh(argv[2]).mesh;
    scale_in_place(mesh, layout.scale_to_mm);
    MoldOptions options;
    options.check = false;
    options.mesh_tolerance_mm = std::atof(argv[3]);
    const std::filesystem::path out = argv[4];
    std::filesystem::create_directories(out);
    const MoldResult r = run_moldgen(mesh, layout, options);
    write_mesh(r.mold_mm, out / "flexmold.stl");
    write_mesh(r.mold_mm, out / "flexmold.3mf", MeshEncoding::kBinary, {"FlexMold", "TPU 92A"});
    std::printf(
        "tolerance %.3f mm, voxel %.3f mm: %zu faces, STL %.1f MB, 3MF %.1f MB, MoldGen %.1f s\n",
        options.mesh_tolerance_mm, r.voxel_mm, r.mold_mm.triangles.size(),
        megabytes(out / "flexmold.stl"), megabytes(out / "flexmold.3mf"), r.seconds);
    std::printf("self-check: %zu problem(s)%s%s\n", r.check_failures.size(),
                r.check_failures.empty() ? "" : ", first: ",
                r.check_failures.empty() ? "" : r.check_failures.front().c_str());
    bool ok = r.check_failures.empty();
    ok = print_mesh_check(r.mold_mm) && ok;
    if (argc > 5) ok = print_distances(r.mold_mm, argv[5]) && ok;
    return ok ? 0 : 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lean_mold_bench: %s\n", e.what());
    return 1;
  }
}
