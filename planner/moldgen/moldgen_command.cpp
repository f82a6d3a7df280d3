#include "planner/moldgen/moldgen_command.h"

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "planner/cli/command_line.h"
#include "planner/cli/report_stream.h"
#include "planner/errors.h"
#include "planner/io/atomic_file.h"
#include "planner/io/cut_layout.h"
#include "planner/io/mesh_reader.h"
#include "planner/io/mesh_writer.h"
#include "planner/moldgen/mold_generator.h"
#include "planner/moldgen/mold_summary.h"

namespace flexcast {
namespace {

// The mold's material, named in its 3MF (seed: TPU 92A by SLS).
constexpr const char* kMoldMaterial = "TPU 92A";

// Issue 17: a layout that is not removable is refused (exit 3) unless accepted; then
// the refusals are printed and returned, to be recorded in flexmold.json.
std::vector<std::string> check_removable(const CutLayout& layout, const std::string& layout_path,
                                         bool accept, std::FILE* report) {
  const std::vector<std::string> why = layout_refusals(layout);
  if (why.empty()) return why;
  std::string text;
  for (const std::string& w : why) text += (text.empty() ? "" : "; ") + w;
  if (!accept)
    throw NotRemovable(layout_path + ": the layout is not removable: " + text +
                       "; run flexmold unfold again (more patches, a higher max_stretch), or set "
                       "accept_infeasible to build this mold anyway");
  say(report, "warning: building a mold from a layout that is not removable (accepted): %s\n",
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
  doc["mesh_tolerance_mm"] = options.mesh_tolerance_mm;
  doc["faces"] = r.mold_mm.triangles.size();
  doc["full_resolution_faces"] = r.full_faces;
  if (!why.empty()) {
    doc["accepted_infeasible"] = true;
    doc["infeasible_reasons"] = why;
  }
  write_file_atomically(summary, doc.dump(1) + "\n");
}

// The mold's numbers for people.
void print_mold(std::FILE* out, const CutLayout& layout, const MoldOptions& options,
                const MoldResult& r) {
  say(out, "voxel %.3f mm: %s\n", r.voxel_mm, r.voxel_reason.c_str());
  say(out,
      "orientation up (mesh frame) %.4f %.4f %.4f: %zu air-trapping maxima (worst direction %zu)\n",
      r.up_mesh_frame.x(), r.up_mesh_frame.y(), r.up_mesh_frame.z(), r.maxima, r.most_maxima);
  for (const MoldOpening& o : r.openings)
    say(out,
        "  %s at %.2f %.2f %.2f mm (hole %.1f mm, socket %.1f mm), lets out the air of %zu cavity "
        "vertices\n",
        o.pour ? "pour hole" : "air vent ", o.cavity_point_mm.x(), o.cavity_point_mm.y(),
        o.cavity_point_mm.z(), o.hole_diameter_mm, o.socket_diameter_mm, o.covered_vertices);
  say(out, "%zu cuts, %zu pegs; mold %zu vertices, %zu faces; %.1f s\n", layout.cuts.size(), r.pegs,
      r.mold_mm.positions.size(), r.mold_mm.triangles.size(), r.seconds);
  if (options.mesh_error_mm > 0)
    say(out, "lean mesh: %zu of %zu faces, error bound %.3f mm (%.1f s)\n",
        r.mold_mm.triangles.size(), r.full_faces, options.mesh_error_mm, r.lean_seconds);
  say(out, "%zu mold %s of TPU:", r.pieces.size(), r.pieces.size() == 1 ? "piece" : "pieces");
  for (const PrintedPiece& p : r.pieces)
    say(out, " %.2f ml (piece %d, expected %.2f)", p.volume_ml, p.piece, p.expected_volume_ml);
  double cut_mm = 0, open_mm = 0;
  for (const CutOpening& c : r.cut_openings) cut_mm += c.length_mm, open_mm += c.open_length_mm;
  say(out, "\ncuts open along %.1f of %.1f mm\n", open_mm, cut_mm);
  for (const std::string& w : r.warnings) say(out, "warning: %s\n", w.c_str());
}

}  // namespace

MoldgenStageResult run_moldgen_stage(const MoldgenStageOptions& o) {
  const CutLayout layout = read_cut_layout(o.layout);
  MoldgenStageResult out;
  out.accepted_refusals = check_removable(layout, o.layout.string(), o.accept_infeasible, o.report);
  ReadMeshResult read = read_mesh(o.mesh);
  scale_in_place(read.mesh, layout.scale_to_mm);
  out.mold = run_moldgen(read.mesh, layout, o.mold);
  const MoldResult& r = out.mold;
  print_mold(o.report, layout, o.mold, r);

  write_mesh(r.mold_mm, o.output);
  std::filesystem::path threemf = o.output;
  threemf.replace_extension(".3mf");
  if (o.write_3mf && threemf != o.output) {
    write_mesh(r.mold_mm, threemf, MeshEncoding::kBinary,
               {"FlexMold " + o.output.stem().string(), kMoldMaterial});
    out.threemf = threemf;
  }
  out.summary = mold_summary_path(o.output);
  write_mold_summary(summarize_mold(r, o.mold, o.output.filename().string()), out.summary);
  amend_summary(out.summary, o.mold, r, out.accepted_refusals);
  say(o.report,
      "cast volume: %.2f ml (cavity %.2f ml, mesh %.2f ml, pour channel %.2f ml, vents %.2f ml)\n",
      r.cast_volume_ml, r.cavity_volume_ml, r.mesh_volume_ml, r.pour_channel_volume_ml,
      r.vent_volume_ml);
  say(o.report, "wrote %s%s and %s\n", o.output.string().c_str(),
      o.write_3mf ? (", " + threemf.string()).c_str() : "", out.summary.string().c_str());
  return out;
}

}  // namespace flexcast

namespace flexcast::cli {
namespace {

Eigen::Vector3d parse_vector(const std::string& text, const char* option) {
  std::stringstream in(text);
  Eigen::Vector3d v;
  char c1 = 0, c2 = 0;
  if (!(in >> v.x() >> c1 >> v.y() >> c2 >> v.z()) || c1 != ',' || c2 != ',' || v.norm() == 0)
    throw UsageError(std::string(option) + " takes a non-zero vector X,Y,Z, got '" + text + "'");
  return v;
}

/// The moldgen command's line before it becomes MoldgenStageOptions.
struct MoldgenLine {
  std::string up;
  bool no_pegs = false, no_3mf = false;
};

void add_moldgen_flags(CLI::App& app, MoldgenLine& l, MoldgenStageOptions& o) {
  MoldOptions& m = o.mold;
  add_input(app, "CUT_LAYOUT", o.layout, "the unfold stage's cut_layout.json");
  add_input(app, "MESH", o.mesh, "the mesh the layout was made on");
  add_output(app, o.output, "flexmold.stl",
             "the mold (flexmold.json and .3mf are written beside it)");
  add_number(app, "--thickness-mm", m.shell_thickness_mm, "MM", "mold wall (seed: 2-3 mm)");
  add_number(app, "--voxel-mm", m.voxel_mm, "MM",
             "voxel of the mold's field (0: min(gap / 1.8, thickness / 8))");
  add_number(app, "--gap-mm", m.cut_gap_mm, "MM", "cut gap at the inner surface");
  add_number(app, "--cut-angle-deg", m.cut_angle_deg, "DEG", "full opening angle of the V cuts");
  add_number(app, "--shaking-angle-deg", m.vents.shaking_angle_deg, "DEG",
             "tilt of a gentle hand shake, for the vents");
  add_whole_number(app, "--directions", m.vents.directions, "N",
                   "casting directions tried for the vents", 1);
  app.add_option("--up", l.up, "cast with this direction up instead of searching")
      ->type_name("X,Y,Z");
  add_number(app, "--peg-spacing-mm", m.peg_spacing_mm, "MM", "distance between pegs on a cut");
  add_number(app, "--mesh-tolerance-mm", m.mesh_tolerance_mm, "MM",
             "lean mold mesh: adaptive contour within this of the full one (0: every voxel's "
             "triangles; 0.05 recommended)");
  add_number(app, "--mesh-error-mm", m.mesh_error_mm, "MM",
             "lean mold mesh: how far it may be from the full one (0: full resolution)");
  app.add_flag("--no-pegs", l.no_pegs, "no pegs along the cuts");
  app.add_flag("--no-3mf", l.no_3mf, "do not write OUTPUT.3mf");
  app.add_flag("--accept-infeasible", o.accept_infeasible,
               "build from a layout marked not removable (flexmold.json says so)");
}

}  // namespace

int run_moldgen_command(int argc, char** argv, int first) {
  const auto app = command_app("moldgen", "Build the mold from a cut layout (the seed's MoldGen).");
  MoldgenLine l;
  MoldgenStageOptions options;
  add_moldgen_flags(*app, l, options);
  parse_command_line(*app, argc, argv, first);
  options.mold.pegs = !l.no_pegs;
  if (!l.up.empty()) options.mold.vents.forced_up = parse_vector(l.up, "--up");
  options.write_3mf = !l.no_3mf;
  options.report = stdout;
  run_moldgen_stage(options);
  return kExitOk;
}

}  // namespace flexcast::cli
