#include "planner/supportgen/supportgen_command.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>

#include "planner/cli/arguments.h"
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

constexpr const char* kUsage =
    "usage: flexmold supportgen flexmold.stl -o support.stl [--gcode support.gcode] [--profile "
    "INI] [--name TEXT] [--clearance-mm 0.6] [--cradle-fraction 0.35] [--voxel-mm 0.5] [--shell] "
    "[--wall-mm 1.6] [--rib-spacing-mm 20]";

// The command line's options; every default is SupportOptions'.
SupportgenStageOptions parse_supportgen_options(const Arguments& args) {
  SupportgenStageOptions o;
  o.mold = args.positionals().front();
  o.output = args.get("-o", "");
  o.gcode = args.get("--gcode", "");
  o.profile = args.get("--profile", "");
  o.label = args.get("--name", "");
  SupportOptions& options = o.support;
  options.clearance_mm = args.number("--clearance-mm", options.clearance_mm);
  options.cradle_height_fraction = args.number("--cradle-fraction", options.cradle_height_fraction);
  options.voxel_mm = args.number("--voxel-mm", options.voxel_mm);
  options.wall_mm = args.number("--wall-mm", options.wall_mm);
  options.rib_spacing_mm = args.number("--rib-spacing-mm", options.rib_spacing_mm);
  options.shell = args.has("--shell");
  return o;
}

}  // namespace

int run_supportgen_command(int argc, char** argv, int first) {
  Arguments args;
  args.option("-o").option("--gcode").option("--profile").option("--name").option("--clearance-mm");
  args.option("--cradle-fraction")
      .option("--voxel-mm")
      .option("--wall-mm")
      .option("--rib-spacing-mm")
      .flag("--shell");
  args.parse(argc, argv, first);
  if (args.positionals().size() != 1 || args.get("-o", "").empty()) throw UsageError(kUsage);
  SupportgenStageOptions options = parse_supportgen_options(args);
  options.report = stdout;
  run_supportgen_stage(options);
  return kExitOk;
}

}  // namespace flexcast::cli
