#include "planner/repair/repair_command.h"

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "planner/cli/command_line.h"
#include "planner/cli/report_stream.h"
#include "planner/errors.h"
#include "planner/io/atomic_file.h"
#include "planner/io/mesh_reader.h"
#include "planner/io/mesh_writer.h"
#include "planner/units.h"

namespace flexcast::cli {
namespace {

nlohmann::json counts_json(const MeshCheckResult& c) {
  return {{"vertices", c.vertices},
          {"faces", c.faces},
          {"components", c.components},
          {"self_intersections", c.self_intersections},
          {"holes", c.boundary_loops},
          {"boundary_edges", c.boundary_edges},
          {"non_manifold_edges", c.non_manifold_edges},
          {"non_manifold_vertices", c.non_manifold_vertices},
          {"orientable", c.orientable},
          {"flipped_faces", c.flipped_faces},
          {"outward", c.outward},
          {"degenerate_faces", c.degenerate_faces},
          {"needle_faces", c.needle_faces},
          {"volume_ml", c.volume_ml},
          {"valid", c.valid()}};
}

std::string counts_line(const MeshCheckResult& c) {
  char line[400];
  std::snprintf(line, sizeof line,
                "self-intersections %zu, holes %zu (%zu boundary edges), non-manifold edges %zu, "
                "non-manifold "
                "vertices %zu, flipped faces %zu, inward %s, degenerate faces %zu, needles %zu, "
                "components %zu",
                c.self_intersections, c.boundary_loops, c.boundary_edges, c.non_manifold_edges,
                c.non_manifold_vertices, c.flipped_faces,
                c.consistently_oriented && !c.outward ? "yes" : "no", c.degenerate_faces,
                c.needle_faces, c.components);
  return line;
}

void print_text(std::FILE* out, const RepairResult& r, const RepairOptions& o,
                const std::string& path, const UnitConversion& units) {
  say(out, "%s: %zu vertices, %zu faces, %.3f ml\n", path.c_str(), r.before.vertices,
      r.before.faces, r.before.volume_ml);
  if (!units.note.empty()) say(out, "  %s\n", units.note.c_str());
  say(out, "  before: %s\n", counts_line(r.before).c_str());
  if (!r.changed) say(out, "  the mesh is already valid: nothing changed\n");
  for (const RepairChange& c : r.changes) say(out, "  changed: %s\n", c.message.c_str());
  for (std::size_t i = 0; i < r.holes.size(); ++i)
    say(out, "  hole %zu: %zu edges, perimeter %.3f mm, span %.3f mm, patch %.3f mm2\n", i + 1,
        r.holes[i].boundary_edges, r.holes[i].perimeter_mm, r.holes[i].span_mm,
        r.holes[i].area_mm2);
  say(out, "  after:  %s\n", counts_line(r.after).c_str());
  const double change_pct =
      r.before.volume_ml != 0 ? 100 * (r.after.volume_ml - r.before.volume_ml) / r.before.volume_ml
                              : 0;
  say(out, "  volume %.3f ml -> %.3f ml (%+.2f %%), faces %zu -> %zu\n", r.before.volume_ml,
      r.after.volume_ml, change_pct, r.before.faces, r.after.faces);
  say(out,
      "  deviation from the valid input: max %.4f mm, p99 %.4f mm over %zu samples (bound %.4g "
      "mm%s)\n",
      r.deviation.max_mm, r.deviation.p99_mm, r.deviation.samples, o.max_deviation_mm,
      r.deviation_within_bound ? "" : ", EXCEEDED: a smaller --voxel-mm keeps the rebuild closer");
}

}  // namespace

nlohmann::json repair_report_json(const RepairResult& r, const RepairOptions& o) {
  nlohmann::json changes = nlohmann::json::array(), holes = nlohmann::json::array();
  for (const RepairChange& c : r.changes)
    changes.push_back({{"key", c.key}, {"count", c.count}, {"message", c.message}});
  for (const repair::HoleReport& h : r.holes)
    holes.push_back({{"boundary_edges", h.boundary_edges},
                     {"perimeter_mm", h.perimeter_mm},
                     {"span_mm", h.span_mm},
                     {"area_mm2", h.area_mm2}});
  return {{"repaired", r.repaired},
          {"changed", r.changed},
          {"failure", r.failure},
          {"before", counts_json(r.before)},
          {"after", counts_json(r.after)},
          {"changes", changes},
          {"holes", holes},
          {"rebuilt", r.rebuilt},
          {"faces_cut", r.faces_cut},
          {"patch_deviation_mm", r.patch_deviation_mm},
          {"voxel_mm", r.voxel_mm},
          {"volume_before_ml", r.before.volume_ml},
          {"volume_after_ml", r.after.volume_ml},
          {"faces_before", r.before.faces},
          {"faces_after", r.after.faces},
          {"deviation",
           {{"max_mm", r.deviation.max_mm},
            {"p99_mm", r.deviation.p99_mm},
            {"samples", r.deviation.samples},
            {"bound_mm", o.max_deviation_mm},
            {"within_bound", r.deviation_within_bound}}}};
}

}  // namespace flexcast::cli

namespace flexcast {

RepairStageResult run_repair_stage(const RepairStageOptions& o) {
  format_from_extension(o.output);  // an unknown output format fails before the work
  ReadMeshResult read = read_mesh(o.mesh);
  const UnitConversion units =
      convert_to_mm_in_place(read.mesh, o.unit, o.size_mm, read.declared_units);
  RepairStageResult out;
  out.repair = repair_mesh(read.mesh, o.repair);
  const RepairResult& result = out.repair;
  nlohmann::json report = cli::repair_report_json(result, o.repair);
  report["file"] = o.mesh;
  report["output"] = result.repaired ? nlohmann::json(o.output) : nlohmann::json(nullptr);
  report["units"] = {{"unit", std::string(unit_name(units.unit))},
                     {"scale_to_mm", units.scale_to_mm},
                     {"note", units.note}};
  if (result.repaired) write_mesh(result.mesh, o.output);
  if (!o.json.empty()) write_file_atomically(o.json, report.dump(2) + "\n");
  out.json = report.dump(2);
  cli::print_text(o.report, result, o.repair, o.mesh, units);
  return out;
}

}  // namespace flexcast

namespace flexcast::cli {
namespace {

/// The repair command's line before it becomes RepairStageOptions.
struct RepairLine {
  std::string units = "m";
  bool json = false;
};

void add_repair_flags(CLI::App& app, RepairLine& l, RepairStageOptions& o) {
  RepairOptions& r = o.repair;
  add_input(app, "MESH", o.mesh, "the mesh to repair");
  add_output(app, o.output, "FIXED", "the repaired mesh (OBJ, PLY, STL or OFF; in mm)");
  add_mesh_scale(app, l.units, o.size_mm, "the file's unit: auto, m, cm or mm");
  app.add_option("--voxel-mm", r.voxel_mm,
                 "level-set voxel of a rebuild, mm (default: from the bound and the size)")
      ->type_name("MM")
      ->check(number_above(0, false, " mm"));
  add_number_above(app, "--max-deviation-mm", r.max_deviation_mm, "MM",
                   "how far the repaired surface may move from the valid input, mm", 0, false,
                   " mm");
  app.add_flag("--keep-components", r.keep_components,
               "keep every component (default: drop debris, keep the artefact)");
  app.add_flag("--rebuild", r.force_rebuild, "rebuild as a level set even when local fixes do");
  app.add_option("--report", o.json, "also write the report as JSON to this file")
      ->type_name("report.json");
  app.add_flag("--json", l.json, "the report as JSON on stdout, for programs");
}

}  // namespace

int run_repair_command(int argc, char** argv, int first) {
  const auto app = command_app("repair", "Make a mesh castable: close, manifold, one shell.");
  RepairLine l;
  RepairStageOptions o;
  add_repair_flags(*app, l, o);
  parse_command_line(*app, argc, argv, first);
  format_from_extension(o.output);  // an unknown output format fails before the options
  o.unit = parse_length_unit(l.units);
  o.report = l.json ? nullptr : stdout;
  const RepairStageResult r = run_repair_stage(o);
  if (l.json) std::cout << r.json << '\n';
  if (!r.repair.repaired) {
    std::fprintf(stderr, "%s: cannot repair: %s\n", o.mesh.c_str(), r.repair.failure.c_str());
    return kExitInvalidMesh;
  }
  if (!l.json)
    std::printf("repaired: wrote %s in millimetres (read it with --units mm)\n", o.output.c_str());
  return kExitOk;
}

}  // namespace flexcast::cli
