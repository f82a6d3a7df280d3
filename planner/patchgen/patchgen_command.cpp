#include "planner/patchgen/patchgen_command.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <numbers>

#include "planner/cli/command_line.h"
#include "planner/cli/report_stream.h"
#include "planner/errors.h"
#include "planner/extraction/mold_piece.h"
#include "planner/io/cut_layout.h"
#include "planner/io/mesh_reader.h"
#include "planner/patchgen/patch_ply.h"
#include "planner/patchgen/patchgen.h"
#include "planner/render/ray_cast_renderer.h"
#include "planner/units.h"

namespace flexcast {
namespace {

void validate(const PatchgenStageOptions& o) {
  if (o.size_mm < 0) throw InvalidOption("size_mm", "must be positive");
  if (o.patchgen.iterations < 0 || o.patchgen.iterations > 1000)
    throw InvalidOption("iterations", "must be in 0..1000");
  if (o.merge_angle_deg < 0 || o.merge_angle_deg > 180)
    throw InvalidOption("merge_angle_deg", "must be in 0..180");
  if (!(o.patchgen.stretch_limit > 1)) throw InvalidOption("stretch_limit", "must exceed 1");
}

// --png (patches in colour) and --stretch-png (each face's stretch against the limit).
void write_patch_pictures(const PatchgenStageOptions& o, const IndexedMesh& mesh,
                          const PatchGenResult& result) {
  const PatchGenOptions& options = o.patchgen;
  const std::filesystem::path& png = o.png;
  const std::filesystem::path& stretch_png = o.stretch_png;
  if (!png.empty()) {
    std::vector<Rgb> colours(mesh.triangles.size());
    for (std::size_t f = 0; f < colours.size(); ++f)
      colours[f] = patch_colour(result.patch_of_face[f]);
    write_png(render_face_colours(mesh, colours), png);
  }
  if (!stretch_png.empty()) {
    if (!options.check_removable)
      throw InvalidOption("stretch_png",
                          "needs the removability check, which check_removable turned off");
    write_png(render_face_colours(
                  mesh, stretch_face_colours(result.face_max_stretch, options.stretch_limit)),
              stretch_png);
  }
}

// --frames-dir: a few frames of the worst patch's extraction, the cast in grey, the piece coloured
// by its per-triangle maximum stretch so far against the limit.
void write_extraction_frames(const std::filesystem::path& frames_dir, const IndexedMesh& mesh,
                             const PatchGenResult& result, const PatchGenOptions& options) {
  std::filesystem::create_directories(frames_dir);
  std::vector<std::uint32_t> faces;
  for (std::uint32_t f = 0; f < result.patch_of_face.size(); ++f)
    if (result.patch_of_face[f] == result.worst_patch) faces.push_back(f);
  const MoldPiece piece = make_mold_piece(mesh, faces);
  ExtractionOptions frames = options.extraction;
  frames.record_frames_every = 1;
  const ExtractionCast cast(mesh);
  const ExtractionResult r = simulate_extraction(cast, piece.mesh, frames);
  const std::size_t count = std::min<std::size_t>(6, r.frames.size());
  for (std::size_t k = 0; k < count; ++k) {
    const std::size_t index = count > 1 ? k * (r.frames.size() - 1) / (count - 1) : 0;
    IndexedMesh scene = mesh;
    std::vector<Rgb> colours(scene.triangles.size(), Rgb{170, 170, 170});
    const auto offset = static_cast<std::uint32_t>(scene.positions.size());
    scene.positions.insert(scene.positions.end(), r.frames[index].begin(), r.frames[index].end());
    for (std::size_t t = 0; t < r.simulation_mesh.triangles.size(); ++t) {
      const Triangle& tri = r.simulation_mesh.triangles[t];
      scene.triangles.push_back({tri[0] + offset, tri[1] + offset, tri[2] + offset});
      colours.push_back(stretch_colour(r.simulation_face_max_stretch[t], options.stretch_limit));
    }
    char name[64];
    std::snprintf(name, sizeof name, "extraction_%02zu_step_%04d.png", k, r.frame_steps[index]);
    write_png(render_face_colours(scene, colours), frames_dir / name);
  }
}

// The result for people.
void print_patchgen_report(std::FILE* out, const PatchgenStageOptions& o,
                           const PatchgenStageResult& r) {
  const PatchGenOptions& options = o.patchgen;
  const PatchGenResult& result = r.patchgen;
  const UnitConversion& units = r.units;
  const std::string path = o.mesh.string();
  const char* layout = options.method == PatchLayoutMethod::kVsa ? "vsa" : "voronoi";
  if (!units.note.empty()) say(out, "%s\n", units.note.c_str());
  say(out,
      "%s: %zu patches (%s: %zu regions, %zu splits into disks, %zu merges below %.2f deg, "
      "%zu splits of patches that did not come off), %zu boundary polylines, %.1f mm of candidate "
      "cuts, %.2f s\n",
      path.c_str(), result.patches, layout, result.initial_regions, result.splits, result.merges,
      o.merge_angle_deg, result.refinement_splits, result.boundaries.size(), r.cut_length_mm,
      r.seconds);
  if (options.check_removable) {
    say(out,
        "removability: worst patch %d, max principal stretch %.4f (limit %.3f); %zu of %zu patches "
        "not removable on their own\n",
        result.worst_patch, result.worst_stretch, options.stretch_limit, result.not_removable,
        result.patches);
  }
}

}  // namespace

PatchgenStageResult run_patchgen_stage(const PatchgenStageOptions& o) {
  validate(o);
  PatchGenOptions options = o.patchgen;
  options.merge_angle_rad = o.merge_angle_deg * std::numbers::pi / 180.0;
  ReadMeshResult read = read_mesh(o.mesh);
  PatchgenStageResult out;
  out.units = convert_to_mm_in_place(read.mesh, o.unit, o.size_mm, read.declared_units);
  const auto start = std::chrono::steady_clock::now();
  out.patchgen = run_patchgen(read.mesh, options);
  const PatchGenResult& result = out.patchgen;
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  write_patch_ply(read.mesh, result.patch_of_face, result.boundaries, o.output);
  for (const PatchBoundary& b : result.boundaries) out.cut_length_mm += b.length_mm;
  if (!o.cuts.empty()) {
    CutLayout cuts = patch_cut_layout(read.mesh, result, options);
    cuts.mesh_file = o.mesh.string();
    cuts.scale_to_mm = out.units.scale_to_mm;
    write_cut_layout(cuts, o.cuts);
  }
  write_patch_pictures(o, read.mesh, result);
  if (!o.frames_dir.empty() && result.worst_patch >= 0)
    write_extraction_frames(o.frames_dir, read.mesh, result, options);
  print_patchgen_report(o.report, o, out);
  return out;
}

}  // namespace flexcast

namespace flexcast::cli {
namespace {

/// The patchgen command's line before it becomes PatchgenStageOptions.
struct PatchgenLine {
  std::string layout = "vsa", units = "m";
  bool json = false, no_removability = false;
};

void add_patchgen_flags(CLI::App& app, PatchgenLine& l, PatchgenStageOptions& o) {
  PatchGenOptions& p = o.patchgen;
  add_input(app, "MESH", o.mesh, "the artefact's mesh");
  add_output(app, o.output, "patches.ply", "the patches, as a PLY with a patch per face (mm)");
  app.add_option("--layout", l.layout, "vsa (the seed's) or voronoi")
      ->type_name("METHOD")
      ->capture_default_str()
      ->check(CLI::IsMember({"vsa", "voronoi"}));
  add_whole_number(app, "--patches", p.patches, "N",
                   "initial patches (0: 300 per 200K faces, at least 16)", 0, " (0: automatic)");
  add_whole_number(app, "--iterations", p.iterations, "K", "VSA or Lloyd rounds, 0..1000", 0);
  app.add_option("--merge-angle-deg", o.merge_angle_deg,
                 "merge neighbours whose normals differ less, degrees")
      ->type_name("DEG")
      ->capture_default_str()
      ->check(finite_number());
  app.add_option("--stretch-limit", p.stretch_limit, "a patch comes off below this stretch")
      ->type_name("S")
      ->capture_default_str()
      ->check(finite_number());
  app.add_flag("--no-removability", l.no_removability,
               "skip the extraction simulation of each patch");
  app.add_option("--cuts", o.cuts, "also write the patches as a cut layout")
      ->type_name("cut_layout.json");
  add_mesh_scale(app, l.units, o.size_mm, "the file's unit: auto, m, cm or mm");
  app.add_flag("--json", l.json, "the result as JSON on stdout, for programs");
  app.add_option("--png", o.png, "a picture of the patches")->type_name("layout.png");
  app.add_option("--stretch-png", o.stretch_png, "a picture of each face's stretch")
      ->type_name("stretch.png");
  app.add_option("--frames-dir", o.frames_dir, "frames of the worst patch's extraction")
      ->type_name("DIR");
}

// The result for people, or with --json for programs.
void print_patchgen_json(const PatchgenStageOptions& o, const PatchgenStageResult& r) {
  const PatchGenOptions& options = o.patchgen;
  const PatchGenResult& result = r.patchgen;
  nlohmann::json j = {{"file", o.mesh.string()},
                      {"layout", options.method == PatchLayoutMethod::kVsa ? "vsa" : "voronoi"},
                      {"patches", result.patches},
                      {"initial_regions", result.initial_regions},
                      {"splits", result.splits},
                      {"merges", result.merges},
                      {"refinement_splits", result.refinement_splits},
                      {"boundaries", result.boundaries.size()},
                      {"total_cut_length_mm", r.cut_length_mm},
                      {"removability_checked", options.check_removable},
                      {"worst_stretch", result.worst_stretch},
                      {"worst_patch", result.worst_patch},
                      {"not_removable", result.not_removable},
                      {"stretch_limit", options.stretch_limit},
                      {"scale_to_mm", r.units.scale_to_mm},
                      {"seconds", r.seconds}};
  std::cout << j.dump(2) << '\n';
}

}  // namespace

int run_patchgen_command(int argc, char** argv, int first) {
  const auto app = command_app("patchgen", "The initial patch layout (the seed's PatchGen).");
  PatchgenLine l;
  PatchgenStageOptions o;
  add_patchgen_flags(*app, l, o);
  parse_command_line(*app, argc, argv, first);
  o.patchgen.method = l.layout == "voronoi" ? PatchLayoutMethod::kVoronoi : PatchLayoutMethod::kVsa;
  o.patchgen.check_removable = !l.no_removability;
  o.unit = parse_length_unit(l.units);
  if (!l.json) o.report = stdout;
  const PatchgenStageResult result = run_patchgen_stage(o);
  if (l.json) print_patchgen_json(o, result);
  return kExitOk;
}

}  // namespace flexcast::cli
