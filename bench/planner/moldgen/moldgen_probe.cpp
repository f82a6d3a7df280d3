// MoldGen on a mesh and its cut layout with the self-check reported instead of thrown, plus the
// tests' independent probe of the cuts on the mold mesh: the numbers behind issue 23. By hand:
//   build/bench/planner/moldgen/moldgen_probe CUT_LAYOUT.json MESH [VOXEL_MM] [--no-pegs]
//   build/bench/planner/moldgen/moldgen_probe --mold flexmold.stl flexmold.json CUT_LAYOUT.json
//   MESH
// (the second form probes a mold written earlier, e.g. by an older flexmold).
// Exit status 0 when the mold has one component per layout piece, each within 5 % of its expected
// volume, MoldGen's self-check passed and the independent probe found every cut open; 2 otherwise
// (bench/planner/moldgen/moldgen_cases.sh runs it on the shared meshes).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "planner/io/cut_layout.h"
#include "planner/io/mesh_reader.h"
#include "planner/moldgen/mold_generator.h"
#include "planner/moldgen/mold_geometry.h"
#include "planner/moldgen/mold_summary.h"
#include "tests/planner/moldgen/mold_test_support.h"

namespace {

using namespace flexcast;

// Closed stations of the independent probe, as runs along each cut (mesh frame positions).
void print_closed(const testing::CutProbe& p) {
  std::map<std::uint32_t, std::vector<std::size_t>> by_cut;
  for (std::size_t i = 0; i < p.closed_mm.size(); ++i) by_cut[p.closed_cut[i]].push_back(i);
  for (const auto& [cut, stations] : by_cut) {
    std::printf("  cut %u: %zu closed station(s)", cut, stations.size());
    for (std::size_t k = 0; k < stations.size() && k < 6; ++k) {
      const Eigen::Vector3d& q = p.closed_mm[stations[k]];
      std::printf(" [%.2f %.2f %.2f d%d]", q.x(), q.y(), q.z(), p.closed_depth[stations[k]]);
    }
    std::printf("%s\n", stations.size() > 6 ? " ..." : "");
  }
}

bool print_probe(const IndexedMesh& mold, const Eigen::Matrix3d& rotation, const IndexedMesh& mesh,
                 const CutLayout& layout, double wall_mm) {
  const testing::CutProbe p = testing::probe_cuts(mold, rotation, mesh, layout, wall_mm);
  std::printf("independent probe: %.1f of %.1f mm open (%.2f %% closed, %zu of %zu stations)",
              p.open_mm, p.length_mm, 100 * (1 - p.open_mm / p.length_mm), p.closed_stations,
              p.stations);
  if (p.closed_stations)
    std::printf(", first closed on cut %u at %.2f %.2f %.2f mm", p.first_closed_cut,
                p.first_closed_mm.x(), p.first_closed_mm.y(), p.first_closed_mm.z());
  std::printf("\n");
  print_closed(p);
  return p.closed_stations == 0;
}

// Every mold component far smaller than the largest: where it is (mold and mesh frame), how big,
// how far from the object's surface and from the nearest cut.
void print_small_components(const MoldResult& r, const IndexedMesh& mesh, const CutLayout& layout) {
  std::size_t count = 0;
  const std::vector<std::uint32_t> comp = testing::face_components(r.mold_mm, &count);
  std::vector<double> mm3(count, 0);
  std::vector<Eigen::Vector3d> lo(count, Eigen::Vector3d::Constant(1e9)),
      hi(count, Eigen::Vector3d::Constant(-1e9));
  for (std::size_t f = 0; f < r.mold_mm.triangles.size(); ++f) {
    const Triangle& t = r.mold_mm.triangles[f];
    const auto& P = r.mold_mm.positions;
    mm3[comp[f]] += P[t[0]].dot(P[t[1]].cross(P[t[2]])) / 6;
    for (int k = 0; k < 3; ++k)
      lo[comp[f]] = lo[comp[f]].cwiseMin(P[t[k]]), hi[comp[f]] = hi[comp[f]].cwiseMax(P[t[k]]);
  }
  const double largest = *std::max_element(mm3.begin(), mm3.end());
  for (std::size_t c = 0; c < count; ++c) {
    if (mm3[c] > 0.01 * largest) continue;
    const Eigen::Vector3d centre = 0.5 * (lo[c] + hi[c]), in_mesh = r.rotation.transpose() * centre;
    double surface = 1e9;
    for (const Triangle& t : mesh.triangles) {
      Eigen::Vector3d w;
      surface = std::min(surface, (in_mesh - mold_detail::closest_on_triangle(
                                                 in_mesh, mesh.positions[t[0]],
                                                 mesh.positions[t[1]], mesh.positions[t[2]], &w))
                                      .norm());
    }
    const CutPlace place = nearest_cut_place(layout, in_mesh);
    std::printf(
        "  small component %.4f mm3, %.2f x %.2f x %.2f mm, at (%.2f, %.2f, %.2f) mold frame, "
        "(%.2f, %.2f, %.2f) mesh frame, %.2f mm from the object, cut %lld at %.1f mm, %.2f mm "
        "away\n",
        mm3[c], hi[c].x() - lo[c].x(), hi[c].y() - lo[c].y(), hi[c].z() - lo[c].z(), centre.x(),
        centre.y(), centre.z(), in_mesh.x(), in_mesh.y(), in_mesh.z(), surface,
        static_cast<long long>(place.cut), place.along_mm, place.distance_mm);
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 6 && std::string(argv[1]) == "--mold") {
    const IndexedMesh mold = read_mesh(argv[2]).mesh;
    const MoldSummary summary = read_mold_summary(argv[3]);
    const CutLayout layout = read_cut_layout(argv[4]);
    IndexedMesh mesh = read_mesh(argv[5]).mesh;
    scale_in_place(mesh, layout.scale_to_mm);
    return print_probe(mold, summary.rotation, mesh, layout, summary.shell_thickness_mm) ? 0 : 2;
  }
  if (argc < 3) {
    std::fprintf(stderr, "usage: moldgen_probe CUT_LAYOUT.json MESH [VOXEL_MM]\n");
    return 1;
  }
  const CutLayout layout = read_cut_layout(argv[1]);
  IndexedMesh mesh = read_mesh(argv[2]).mesh;
  scale_in_place(mesh, layout.scale_to_mm);
  MoldOptions options;
  options.check = false;
  for (int i = 3; i < argc; ++i) {  // [VOXEL_MM] [--no-pegs] [--no-openings]
    const std::string arg = argv[i];
    if (arg == "--no-pegs")
      options.pegs = false;
    else if (arg == "--no-openings")
      options.openings = false;
    else
      options.voxel_mm = std::atof(argv[i]);
  }
  const MoldResult r = run_moldgen(mesh, layout, options);
  std::printf("voxel %.3f mm, %zu cuts, %zu pegs, %zu faces, %.1f s\n", r.voxel_mm,
              layout.cuts.size(), r.pegs, r.mold_mm.triangles.size(), r.seconds);
  std::printf(
      "mold frame = R * mesh frame, R rows: [%.4f %.4f %.4f] [%.4f %.4f %.4f] [%.4f %.4f %.4f]\n",
      r.rotation(0, 0), r.rotation(0, 1), r.rotation(0, 2), r.rotation(1, 0), r.rotation(1, 1),
      r.rotation(1, 2), r.rotation(2, 0), r.rotation(2, 1), r.rotation(2, 2));
  for (const MoldOpening& o : r.openings)
    std::printf(
        "  %s at (%.2f, %.2f, %.2f) mm in the mold frame, socket %.1f mm wide, top at z %.1f mm\n",
        o.pour ? "pour hole" : "vent", o.cavity_point_mm.x(), o.cavity_point_mm.y(),
        o.cavity_point_mm.z(), o.socket_outer_diameter_mm, o.socket_top_z_mm);
  double length = 0, open = 0;
  for (const CutOpening& c : r.cut_openings) length += c.length_mm, open += c.open_length_mm;
  std::printf("self-check: %.1f of %.1f mm open (%.2f %% closed)\n", open, length,
              100 * (1 - open / length));
  bool pieces_ok = r.pieces.size() == layout.pieces;
  for (const PrintedPiece& p : r.pieces) {
    pieces_ok =
        pieces_ok && p.piece >= 0 && std::abs(p.volume_ml / p.expected_volume_ml - 1) <= 0.05;
    std::printf(
        "  component: piece %d, %.3f ml, expected %.3f ml (%+.1f %%), area x wall %.3f ml\n",
        p.piece, p.volume_ml, p.expected_volume_ml, 100 * (p.volume_ml / p.expected_volume_ml - 1),
        p.area_cm2 * 100 * options.shell_thickness_mm / 1000);
  }
  std::printf("mold components: %zu; layout pieces: %zu: %s\n", r.pieces.size(), layout.pieces,
              pieces_ok ? "match" : "MISMATCH");
  for (std::size_t i = 0; i < r.check_failures.size() && i < 40; ++i)
    std::printf("  %s\n", r.check_failures[i].c_str());
  if (r.check_failures.size() > 40) std::printf("  ... %zu more\n", r.check_failures.size() - 40);
  print_small_components(r, mesh, layout);
  const bool all_open =
      print_probe(r.mold_mm, r.rotation, mesh, layout, options.shell_thickness_mm);
  return pieces_ok && all_open && r.check_failures.empty() ? 0 : 2;
}
