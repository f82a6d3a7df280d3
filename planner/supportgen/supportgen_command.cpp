#include "planner/supportgen/supportgen_command.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>

#include "planner/cli/command_line.h"
#include "planner/cli/report_stream.h"
#include "planner/errors.h"
#include "planner/io/mesh_reader.h"
#include "planner/io/mesh_writer.h"
#include "planner/moldgen/mold_summary.h"

namespace flexcast {

SupportgenStageResult run_supportgen_stage(const SupportgenStageOptions& o) {
  SupportOptions options = o.support;
  std::string name = o.mold.stem().string();
  std::transform(name.begin(), name.end(), name.begin(),
                 [](unsigned char ch) { return std::toupper(ch); });
  options.label = o.label.empty() ? name : o.label;
  const std::filesystem::path summary = mold_summary_path(o.mold);
  if (std::filesystem::exists(summary)) {
    options.openings = read_mold_summary(summary).openings;
  } else {
    say(o.report, "note: %s not found; keeping clear of openings only by the mold's shape\n",
        summary.string().c_str());
  }

  const IndexedMesh mold = read_mesh(o.mold).mesh;
  SupportgenStageResult out;
  out.support = run_supportgen(mold, options);
  const SupportResult& r = out.support;
  write_mesh(r.support_mm, o.output);
  say(o.report,
      "support: %s, %zu faces, %.1f ml of PLA, base at z %.2f mm, cradle up to z %.2f mm, label "
      "'%s' (%zu pixels)\n",
      options.shell ? "shell" : "solid", r.support_mm.triangles.size(), r.volume_ml, r.base_z_mm,
      r.cradle_top_z_mm, options.label.c_str(), r.label_pixels);
  say(o.report, "wrote %s\n", o.output.string().c_str());
  if (!o.gcode.empty()) {
    SliceOptions slice;
    slice.profile = o.profile;
    out.slice = slice_with_prusaslicer(o.output, o.gcode, slice);
    const SliceResult& s = out.slice;
    say(o.report,
        "sliced with PrusaSlicer: %zu G-code lines, estimated print time %s (%.0f s), wrote %s\n",
        s.gcode_lines, s.estimated_text.c_str(), s.estimated_print_s, o.gcode.string().c_str());
  }
  return out;
}

}  // namespace flexcast

namespace flexcast::cli {
namespace {

void add_supportgen_flags(CLI::App& app, SupportgenStageOptions& o) {
  SupportOptions& s = o.support;
  add_input(app, "MOLD", o.mold, "MoldGen's flexmold.stl (its flexmold.json beside it)");
  add_output(app, o.output, "support.stl", "the support to write");
  app.add_option("--gcode", o.gcode, "also slice it with PrusaSlicer into this G-code")
      ->type_name("support.gcode");
  app.add_option("--profile", o.profile, "PrusaSlicer profile (default: the bundled one)")
      ->type_name("INI");
  app.add_option("--name", o.label, "text on the support (default: the mold's name in capitals)")
      ->type_name("TEXT");
  add_number(app, "--clearance-mm", s.clearance_mm, "MM", "gap between the mold and the support");
  add_number(app, "--cradle-fraction", s.cradle_height_fraction, "F",
             "how far up the mold the cradle reaches, a fraction of its height");
  add_number(app, "--voxel-mm", s.voxel_mm, "MM", "voxel of the support's field");
  app.add_flag("--shell", s.shell, "a skin on ribs instead of the solid block");
  add_number(app, "--wall-mm", s.wall_mm, "MM", "the shell's skin, across (with --shell)");
  add_number(app, "--rib-mm", s.rib_mm, "MM", "thickness of the shell's ribs (with --shell)");
  add_number(
      app, "--rib-spacing-mm", s.rib_spacing_mm, "MM",
      "distance between the shell's ribs, at most a bridge the printer spans (with --shell)");
}

}  // namespace

int run_supportgen_command(int argc, char** argv, int first) {
  const auto app = command_app("supportgen", "The PLA cradle that holds the mold to cast.");
  SupportgenStageOptions options;
  add_supportgen_flags(*app, options);
  parse_command_line(*app, argc, argv, first);
  options.report = stdout;
  run_supportgen_stage(options);
  return kExitOk;
}

}  // namespace flexcast::cli
