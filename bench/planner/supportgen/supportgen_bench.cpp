// SupportGen on a mold made once (flexmold plan ... -o DIR): reads DIR/flexmold.stl and its
// flexmold.json, then for each variant builds the support, writes it and slices it with
// PrusaSlicer, printing one line per variant: volume, faces, supportgen seconds, PrusaSlicer's
// print time, filament (m, cm3, g) and G-code size; NAME.png shows it from above and below. The
// shell's target (issue 18): spot at 120 mm under 2.5 h and 50 cm3 with the shipped profile.
//
//   supportgen_bench DIR OUTDIR [VARIANT ...]
//   VARIANT: NAME[:key=value,...], keys shell=0|1, wall=MM, rib=MM, spacing=MM, profile=INI,
//            slice=0 (build only); default variants: "block" and "shell:shell=1".

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "planner/errors.h"
#include "planner/io/mesh_reader.h"
#include "planner/io/mesh_writer.h"
#include "planner/moldgen/mold_summary.h"
#include "planner/render/ray_cast_renderer.h"
#include "planner/supportgen/prusa_slicer.h"
#include "planner/supportgen/support_generator.h"

namespace {

namespace fs = std::filesystem;
using flexcast::SliceOptions;
using flexcast::SupportOptions;

struct Variant {
  std::string name;
  SupportOptions support;
  SliceOptions slice;
  bool sliced = true;
};

// "shell:wall=1.2,spacing=30" on top of `base`.
Variant parse_variant(const std::string& spec, const SupportOptions& base) {
  Variant v{spec.substr(0, spec.find(':')), base, {}};
  if (spec.find(':') == std::string::npos) return v;
  std::stringstream in(spec.substr(spec.find(':') + 1));
  for (std::string kv; std::getline(in, kv, ',');) {
    const std::string key = kv.substr(0, kv.find('=')), value = kv.substr(kv.find('=') + 1);
    if (key == "shell")
      v.support.shell = value == "1";
    else if (key == "rib")
      v.support.rib_mm = std::stod(value);
    else if (key == "wall")
      v.support.wall_mm = std::stod(value);
    else if (key == "spacing")
      v.support.rib_spacing_mm = std::stod(value);
    else if (key == "slice")
      v.sliced = value != "0";
    else if (key == "profile")
      v.slice.profile = value;
    else
      throw flexcast::UsageError("unknown variant key '" + key + "' in " + spec);
  }
  return v;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void run_variant(const flexcast::IndexedMesh& mold, const Variant& v, const fs::path& out_dir) {
  const auto t0 = std::chrono::steady_clock::now();
  const flexcast::SupportResult r = flexcast::run_supportgen(mold, v.support);
  const double gen_s = seconds_since(t0);
  const fs::path stl = out_dir / (v.name + ".stl"), gcode = out_dir / (v.name + ".gcode");
  flexcast::write_mesh(r.support_mm, stl);
  flexcast::RenderOptions views;  // from above and from below, to see the skin and its ribs
  views.view_directions = {{-1, -0.6, -0.7}, {0.5, 0.8, 0.9}};
  flexcast::write_png(
      flexcast::render_face_colours(
          r.support_mm, std::vector<flexcast::Rgb>(r.support_mm.triangles.size(), {200, 180, 90}),
          views),
      out_dir / (v.name + ".png"));
  std::printf("%-12s %7.1f ml (%zu pillars, %zu anchor walls) %8zu faces  supportgen %5.1f s\n",
              v.name.c_str(), r.volume_ml, r.pillars, r.anchor_walls, r.support_mm.triangles.size(),
              gen_s);
  std::fflush(stdout);
  if (!v.sliced) return;
  const flexcast::SliceResult s = flexcast::slice_with_prusaslicer(stl, gcode, v.slice);
  std::printf(
      "%-12s %7.1f ml %8zu faces  supportgen %5.1f s  print %-12s (%6.0f s)  filament %6.2f m "
      "%6.1f cm3 %6.1f g  gcode %5.1f MB  top z %.1f\n",
      v.name.c_str(), r.volume_ml, r.support_mm.triangles.size(), gen_s, s.estimated_text.c_str(),
      s.estimated_print_s, s.filament_mm / 1000, s.filament_cm3, s.filament_g, s.gcode_bytes / 1e6,
      r.cradle_top_z_mm);
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: supportgen_bench PLAN_DIR OUT_DIR [NAME[:key=value,...] ...]\n");
    return 1;
  }
  try {
    const fs::path dir = argv[1], out_dir = argv[2];
    fs::create_directories(out_dir);
    SupportOptions base;
    base.label = dir.filename().string();
    if (fs::exists(dir / "flexmold.json"))
      base.openings = flexcast::read_mold_summary(dir / "flexmold.json").openings;
    const auto t0 = std::chrono::steady_clock::now();
    const flexcast::IndexedMesh mold = flexcast::read_mesh(dir / "flexmold.stl").mesh;
    std::printf("%s: %zu faces, read in %.1f s\n", (dir / "flexmold.stl").c_str(),
                mold.triangles.size(), seconds_since(t0));
    std::vector<std::string> specs(argv + 3, argv + argc);
    if (specs.empty()) specs = {"block", "shell:shell=1"};
    for (const std::string& spec : specs) run_variant(mold, parse_variant(spec, base), out_dir);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "supportgen_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
