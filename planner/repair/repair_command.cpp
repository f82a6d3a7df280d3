#include "planner/repair/repair_command.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "planner/cli/arguments.h"
#include "planner/cli/report_stream.h"
#include "planner/errors.h"
#include "planner/io/mesh_reader.h"
#include "planner/io/mesh_writer.h"
#include "planner/units.h"

namespace flexcast::cli {
namespace {

constexpr const char* kUsage =
    "usage: flexmold repair MESH -o FIXED [--units auto|m|cm|mm] [--size-mm L] [--voxel-mm V]\n"
    "       [--max-deviation-mm D] [--keep-components] [--json] [--report report.json]";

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

RepairOptions parse_options(const Arguments& args) {
  RepairOptions options;
  options.max_deviation_mm = args.number("--max-deviation-mm", options.max_deviation_mm);
  if (!(options.max_deviation_mm > 0))
    throw UsageError("--max-deviation-mm must be a positive number of millimetres, got " +
                     args.get("--max-deviation-mm", ""));
  options.voxel_mm = args.number("--voxel-mm", options.voxel_mm);
  if (!args.get("--voxel-mm", "").empty() && !(options.voxel_mm > 0))
    throw UsageError("--voxel-mm must be a positive number of millimetres, got " +
                     args.get("--voxel-mm", ""));
  options.keep_components = args.has("--keep-components");
  options.force_rebuild = args.has("--rebuild");
  return options;
}

void write_json_file(const nlohmann::json& report, const std::string& path) {
  const std::string temporary = path + ".partial";
  {
    std::ofstream out(temporary, std::ios::trunc);
    out << report.dump(2) << '\n';
    if (!out) throw IoError(path + ": cannot write the report");
  }
  std::filesystem::rename(temporary, path);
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
  if (!o.json.empty()) cli::write_json_file(report, o.json.string());
  out.json = report.dump(2);
  cli::print_text(o.report, result, o.repair, o.mesh, units);
  return out;
}

}  // namespace flexcast

namespace flexcast::cli {

int run_repair_command(int argc, char** argv, int first) {
  Arguments args;
  args.option("-o")
      .option("--units")
      .option("--size-mm")
      .option("--voxel-mm")
      .option("--max-deviation-mm")
      .option("--report")
      .flag("--keep-components")
      .flag("--json")
      .flag("--rebuild");
  args.parse(argc, argv, first);
  if (args.positionals().empty()) throw UsageError(std::string("no mesh given\n") + kUsage);
  if (args.positionals().size() > 1)
    throw UsageError(std::string("repair takes one mesh\n") + kUsage);
  if (args.get("-o", "").empty()) throw UsageError(std::string("no -o FIXED given\n") + kUsage);
  RepairStageOptions o;
  o.mesh = args.positionals().front();
  o.output = args.get("-o", "");
  format_from_extension(o.output);  // an unknown output format fails before the options
  o.unit = parse_length_unit(args.get("--units", "m"));
  o.size_mm = args.number("--size-mm", 0);
  if (!args.get("--size-mm", "").empty() && !(o.size_mm > 0))
    throw UsageError("--size-mm must be a positive number of millimetres, got " +
                     args.get("--size-mm", ""));
  o.repair = parse_options(args);
  o.json = args.get("--report", "");
  o.report = args.has("--json") ? nullptr : stdout;
  const RepairStageResult r = run_repair_stage(o);
  if (args.has("--json")) std::cout << r.json << '\n';
  if (!r.repair.repaired) {
    std::fprintf(stderr, "%s: cannot repair: %s\n", o.mesh.c_str(), r.repair.failure.c_str());
    return kExitInvalidMesh;
  }
  if (!args.has("--json"))
    std::printf("repaired: wrote %s in millimetres (read it with --units mm)\n", o.output.c_str());
  return kExitOk;
}

}  // namespace flexcast::cli
