#include "planner/moldgen/moldgen_command.h"

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "planner/cli/arguments.h"
#include "planner/errors.h"
#include "planner/io/cut_layout.h"
#include "planner/io/mesh_reader.h"
#include "planner/io/mesh_writer.h"
#include "planner/moldgen/mold_generator.h"
#include "planner/moldgen/mold_summary.h"

namespace flexcast::cli {
namespace {

constexpr const char* kUsage =
    "usage: flexmold moldgen CUT_LAYOUT.json MESH -o flexmold.stl [--thickness-mm 2.5] [--voxel-mm "
    "V] "
    "[--gap-mm 0.3] [--cut-angle-deg 30] [--shaking-angle-deg 10] [--directions 1000] [--up X,Y,Z] "
    "[--peg-spacing-mm 12] [--mesh-error-mm 0] [--no-pegs] [--no-3mf] [--accept-infeasible]";

// Issue 18: the lean mold mesh's error bound by default, mm; 0 writes every voxel's triangles. It
// stays off until the lean mesh meets the 0.05 mm two-sided target (lean_mesh_test.cpp measures
// it).
constexpr double kDefaultMeshErrorMm = 0;
// The mold's material, named in its 3MF (seed: TPU 92A by SLS).
constexpr const char* kMoldMaterial = "TPU 92A";

Eigen::Vector3d parse_vector(const std::string& text, const char* option) {
  std::stringstream in(text);
  Eigen::Vector3d v;
  char c1 = 0, c2 = 0;
  if (!(in >> v.x() >> c1 >> v.y() >> c2 >> v.z()) || c1 != ',' || c2 != ',' || v.norm() == 0)
    throw UsageError(std::string(option) + " takes a non-zero vector X,Y,Z, got '" + text + "'");
  return v;
}

// Issue 17: a layout that is not removable is refused (exit 3) unless --accept-infeasible; then
// the refusals are printed and returned, to be recorded in flexmold.json.
std::vector<std::string> check_removable(const CutLayout& layout, const std::string& layout_path,
                                         bool accept) {
  const std::vector<std::string> why = layout_refusals(layout);
  if (why.empty()) return why;
  std::string text;
  for (const std::string& w : why) text += (text.empty() ? "" : "; ") + w;
  if (!accept)
    throw NotRemovable(
        layout_path + ": the layout is not removable: " + text +
        "; run flexmold unfold again (more patches, a higher --max-stretch), or pass "
        "--accept-infeasible to build this mold anyway");
  std::printf(
      "warning: building a mold from a layout that is not removable (--accept-infeasible): %s\n",
      text.c_str());
  return why;
}

// Adds to flexmold.json what the command knows beyond the mold summary: the cut gap asked for
// and carved, the mesh's error bound and face counts, and, for a layout accepted as infeasible,
// why it is not removable.
void amend_summary(const std::filesystem::path& summary, const MoldOptions& options,
                   const MoldResult& r, const std::vector<std::string>& why) {
  std::ifstream in(summary);
  nlohmann::json doc = nlohmann::json::parse(in);
  in.close();
  doc["cut_gap_mm"] = options.cut_gap_mm;
  doc["carved_cut_gap_mm"] = r.cut_gap_mm;
  doc["mesh_error_mm"] = options.mesh_error_mm;
  doc["faces"] = r.mold_mm.triangles.size();
  doc["full_resolution_faces"] = r.full_faces;
  if (!why.empty()) {
    doc["accepted_infeasible"] = true;
    doc["infeasible_reasons"] = why;
  }
  std::filesystem::path temporary = summary;
  temporary += ".partial";
  {
    std::ofstream out(temporary, std::ios::trunc);
    out << doc.dump(1) << '\n';
    if (!out) throw IoError(summary.string() + ": cannot write");
  }
  std::filesystem::rename(temporary, summary);
}

}  // namespace

int run_moldgen_command(int argc, char** argv, int first) {
  Arguments args;
  args.option("-o")
      .option("--thickness-mm")
      .option("--voxel-mm")
      .option("--gap-mm")
      .option("--cut-angle-deg");
  args.option("--shaking-angle-deg")
      .option("--directions")
      .option("--up")
      .option("--peg-spacing-mm")
      .option("--mesh-error-mm");
  args.flag("--no-pegs").flag("--no-3mf").flag("--accept-infeasible");
  args.parse(argc, argv, first);
  if (args.positionals().size() != 2 || args.get("-o", "").empty()) throw UsageError(kUsage);
  const std::string layout_path = args.positionals()[0], mesh_path = args.positionals()[1];
  const std::filesystem::path out = args.get("-o", "");

  MoldOptions options;
  options.shell_thickness_mm = args.number("--thickness-mm", options.shell_thickness_mm);
  options.voxel_mm = args.number("--voxel-mm", options.voxel_mm);
  options.cut_gap_mm = args.number("--gap-mm", options.cut_gap_mm);
  options.cut_angle_deg = args.number("--cut-angle-deg", options.cut_angle_deg);
  options.vents.shaking_angle_deg =
      args.number("--shaking-angle-deg", options.vents.shaking_angle_deg);
  options.vents.directions =
      static_cast<int>(args.number("--directions", options.vents.directions));
  options.peg_spacing_mm = args.number("--peg-spacing-mm", options.peg_spacing_mm);
  options.pegs = !args.has("--no-pegs");
  options.mesh_error_mm = args.number("--mesh-error-mm", kDefaultMeshErrorMm);
  if (!args.get("--up", "").empty())
    options.vents.forced_up = parse_vector(args.get("--up", ""), "--up");
  if (!(options.shell_thickness_mm > 0))
    throw UsageError("--thickness-mm must be a positive number of millimetres (seed: 2-3), got " +
                     args.get("--thickness-mm", ""));

  const CutLayout layout = read_cut_layout(layout_path);
  const std::vector<std::string> accepted =
      check_removable(layout, layout_path, args.has("--accept-infeasible"));
  ReadMeshResult read = read_mesh(mesh_path);
  scale_in_place(read.mesh, layout.scale_to_mm);
  const MoldResult r = run_moldgen(read.mesh, layout, options);

  std::printf("voxel %.3f mm: %s\n", r.voxel_mm, r.voxel_reason.c_str());
  std::printf(
      "orientation up (mesh frame) %.4f %.4f %.4f: %zu air-trapping maxima (worst direction %zu)\n",
      r.up_mesh_frame.x(), r.up_mesh_frame.y(), r.up_mesh_frame.z(), r.maxima, r.most_maxima);
  for (const MoldOpening& o : r.openings)
    std::printf(
        "  %s at %.2f %.2f %.2f mm (hole %.1f mm, socket %.1f mm), lets out the air of %zu cavity "
        "vertices\n",
        o.pour ? "pour hole" : "air vent ", o.cavity_point_mm.x(), o.cavity_point_mm.y(),
        o.cavity_point_mm.z(), o.hole_diameter_mm, o.socket_diameter_mm, o.covered_vertices);
  std::printf("%zu cuts, %zu pegs; mold %zu vertices, %zu faces; %.1f s\n", layout.cuts.size(),
              r.pegs, r.mold_mm.positions.size(), r.mold_mm.triangles.size(), r.seconds);
  if (options.mesh_error_mm > 0)
    std::printf("lean mesh: %zu of %zu faces, error bound %.3f mm (%.1f s)\n",
                r.mold_mm.triangles.size(), r.full_faces, options.mesh_error_mm, r.lean_seconds);
  std::printf("%zu mold %s of TPU:", r.pieces.size(), r.pieces.size() == 1 ? "piece" : "pieces");
  for (const MoldPiece& p : r.pieces)
    std::printf(" %.2f ml (piece %d, expected %.2f)", p.volume_ml, p.piece, p.expected_volume_ml);
  double cut_mm = 0, open_mm = 0;
  for (const CutOpening& c : r.cut_openings) cut_mm += c.length_mm, open_mm += c.open_length_mm;
  std::printf("\ncuts open along %.1f of %.1f mm\n", open_mm, cut_mm);
  for (const std::string& w : r.warnings) std::printf("warning: %s\n", w.c_str());

  write_mesh(r.mold_mm, out);
  std::filesystem::path threemf = out;
  threemf.replace_extension(".3mf");
  if (!args.has("--no-3mf") && threemf != out)
    write_mesh(r.mold_mm, threemf, MeshEncoding::kBinary,
               {"FlexMold " + out.stem().string(), kMoldMaterial});
  write_mold_summary(summarize_mold(r, options, out.filename().string()), mold_summary_path(out));
  amend_summary(mold_summary_path(out), options, r, accepted);
  std::printf(
      "cast volume: %.2f ml (cavity %.2f ml, mesh %.2f ml, pour channel %.2f ml, vents %.2f ml)\n",
      r.cast_volume_ml, r.cavity_volume_ml, r.mesh_volume_ml, r.pour_channel_volume_ml,
      r.vent_volume_ml);
  std::printf("wrote %s%s and %s\n", out.string().c_str(),
              args.has("--no-3mf") ? "" : (", " + threemf.string()).c_str(),
              mold_summary_path(out).string().c_str());
  return kExitOk;
}

}  // namespace flexcast::cli
