#include "planner/supportgen/supportgen_command.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>

#include "planner/cli/arguments.h"
#include "planner/errors.h"
#include "planner/io/mesh_reader.h"
#include "planner/io/mesh_writer.h"
#include "planner/moldgen/mold_summary.h"
#include "planner/supportgen/prusa_slicer.h"
#include "planner/supportgen/support_generator.h"

namespace flexcast::cli {

int run_supportgen_command(int argc, char** argv, int first) {
  Arguments args;
  args.option("-o").option("--gcode").option("--profile").option("--name").option("--clearance-mm");
  args.option("--cradle-fraction")
      .option("--voxel-mm")
      .option("--wall-mm")
      .option("--rib-spacing-mm")
      .flag("--shell");
  args.parse(argc, argv, first);
  if (args.positionals().size() != 1 || args.get("-o", "").empty())
    throw UsageError(
        "usage: flexmold supportgen flexmold.stl -o support.stl [--gcode support.gcode] [--profile "
        "INI] "
        "[--name TEXT] [--clearance-mm 0.6] [--cradle-fraction 0.35] [--voxel-mm 0.5] [--shell] "
        "[--wall-mm 1.6] "
        "[--rib-spacing-mm 20]");
  const std::filesystem::path mold_path = args.positionals().front();
  SupportOptions options;
  options.clearance_mm = args.number("--clearance-mm", options.clearance_mm);
  options.cradle_height_fraction = args.number("--cradle-fraction", options.cradle_height_fraction);
  options.voxel_mm = args.number("--voxel-mm", options.voxel_mm);
  options.wall_mm = args.number("--wall-mm", options.wall_mm);
  options.rib_spacing_mm = args.number("--rib-spacing-mm", options.rib_spacing_mm);
  options.shell = args.has("--shell");
  std::string name = mold_path.stem().string();
  std::transform(name.begin(), name.end(), name.begin(),
                 [](unsigned char ch) { return std::toupper(ch); });
  options.label = args.get("--name", name);
  const std::filesystem::path summary = mold_summary_path(mold_path);
  if (std::filesystem::exists(summary)) {
    options.openings = read_mold_summary(summary).openings;
  } else {
    std::printf("note: %s not found; keeping clear of openings only by the mold's shape\n",
                summary.string().c_str());
  }

  const IndexedMesh mold = read_mesh(mold_path).mesh;
  const SupportResult r = run_supportgen(mold, options);
  const std::filesystem::path out = args.get("-o", "");
  write_mesh(r.support_mm, out);
  std::printf(
      "support: %s, %zu faces, %.1f ml of PLA, base at z %.2f mm, cradle up to z %.2f mm, label "
      "'%s' (%zu pixels)\n",
      options.shell ? "shell" : "solid", r.support_mm.triangles.size(), r.volume_ml, r.base_z_mm,
      r.cradle_top_z_mm, options.label.c_str(), r.label_pixels);
  std::printf("wrote %s\n", out.string().c_str());
  if (!args.get("--gcode", "").empty()) {
    SliceOptions slice;
    slice.profile = args.get("--profile", "");
    const SliceResult s = slice_with_prusaslicer(out, args.get("--gcode", ""), slice);
    std::printf(
        "sliced with PrusaSlicer: %zu G-code lines, estimated print time %s (%.0f s), wrote %s\n",
        s.gcode_lines, s.estimated_text.c_str(), s.estimated_print_s,
        args.get("--gcode", "").c_str());
  }
  return kExitOk;
}

}  // namespace flexcast::cli
