#include "planner/cli/check_command.h"

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "planner/check/mesh_check.h"
#include "planner/cli/command_line.h"
#include "planner/cli/report_stream.h"
#include "planner/errors.h"
#include "planner/io/atomic_file.h"
#include "planner/io/mesh_reader.h"
#include "planner/units.h"

namespace flexcast {
namespace {

nlohmann::json findings_json(const std::vector<CheckFinding>& findings) {
  nlohmann::json list = nlohmann::json::array();
  for (const CheckFinding& f : findings)
    list.push_back(
        {{"key", f.key}, {"count", f.count}, {"example", f.example}, {"message", f.message}});
  return list;
}

nlohmann::json components_json(const std::vector<MeshComponent>& components) {
  nlohmann::json list = nlohmann::json::array();
  for (const MeshComponent& c : components) {
    const Eigen::Vector3d size = c.bbox_mm.size();
    list.push_back({{"faces", c.faces},
                    {"volume_ml", c.volume_ml},
                    {"size_mm", {size.x(), size.y(), size.z()}}});
  }
  return list;
}

nlohmann::json result_json(const MeshCheckResult& r, const ReadMeshResult& read,
                           const UnitConversion& units, const std::string& path, bool mold) {
  const Eigen::Vector3d size = r.bbox_mm.size();
  return {
      {"file", path},
      {"mold", mold},
      {"component_list", components_json(r.component_list)},
      {"format", std::string(format_name(read.format))},
      {"encoding", read.encoding},
      {"welded_vertices", read.welded_vertices},
      {"valid", r.valid()},
      {"vertices", r.vertices},
      {"faces", r.faces},
      {"edges", r.edges},
      {"components", r.components},
      {"genus", r.genus ? nlohmann::json(*r.genus) : nlohmann::json(nullptr)},
      {"manifold", r.manifold},
      {"non_manifold_edges", r.non_manifold_edges},
      {"non_manifold_vertices", r.non_manifold_vertices},
      {"orientable", r.orientable},
      {"consistently_oriented", r.consistently_oriented},
      {"flipped_faces", r.flipped_faces},
      {"outward", r.outward},
      {"watertight", r.watertight},
      {"boundary_edges", r.boundary_edges},
      {"holes", r.boundary_loops},
      {"self_intersections", r.self_intersections},
      {"degenerate_faces", r.degenerate_faces},
      {"needle_faces", r.needle_faces},
      {"volume_ml", r.volume_ml},
      {"area_cm2", r.area_cm2},
      {"bbox_mm",
       {{"min", {r.bbox_mm.min.x(), r.bbox_mm.min.y(), r.bbox_mm.min.z()}},
        {"max", {r.bbox_mm.max.x(), r.bbox_mm.max.y(), r.bbox_mm.max.z()}},
        {"size", {size.x(), size.y(), size.z()}}}},
      {"units",
       {{"unit", std::string(unit_name(units.unit))},
        {"inferred", units.inferred},
        {"scale_to_mm", units.scale_to_mm},
        {"note", units.note}}},
      {"warnings", findings_json(r.warnings)},
      {"errors", findings_json(r.errors)},
  };
}

const char* yes_no(bool v) {
  return v ? "yes" : "NO";
}

/// The components of a mold, largest first, at most 20 lines.
void print_components(std::FILE* out, const MeshCheckResult& r) {
  constexpr std::size_t kShown = 20;
  say(out, "  %zu components (a mold may have several):\n", r.components);
  for (std::size_t i = 0; i < r.component_list.size() && i < kShown; ++i) {
    const MeshComponent& c = r.component_list[i];
    const Eigen::Vector3d s = c.bbox_mm.size();
    say(out, "    component %zu: %zu faces, volume %.3f ml, %.2f x %.2f x %.2f mm\n", i + 1,
        c.faces, c.volume_ml, s.x(), s.y(), s.z());
  }
  if (r.component_list.size() > kShown)
    say(out, "    ... and %zu smaller components (--json lists all)\n",
        r.component_list.size() - kShown);
}

void print_text(std::FILE* out, std::FILE* defects, const MeshCheckResult& r,
                const ReadMeshResult& read, const UnitConversion& units, const std::string& path,
                bool mold) {
  const Eigen::Vector3d s = r.bbox_mm.size();
  say(out, "%s: %s (%s), %zu vertices, %zu faces\n", path.c_str(),
      std::string(format_name(read.format)).c_str(), read.encoding.c_str(), r.vertices, r.faces);
  if (read.welded_vertices) say(out, "  welded %zu duplicate STL corners\n", read.welded_vertices);
  if (!units.note.empty()) say(out, "  %s\n", units.note.c_str());
  say(out, "  manifold %s, orientable %s, consistently oriented %s, watertight %s\n",
      yes_no(r.manifold), yes_no(r.orientable), yes_no(r.consistently_oriented),
      yes_no(r.watertight));
  say(out, "  self-intersections %zu, components %zu, genus %s\n", r.self_intersections,
      r.components, r.genus ? std::to_string(*r.genus).c_str() : "undefined");
  say(out, "  volume %.3f ml, area %.3f cm2, bounding box %.2f x %.2f x %.2f mm\n", r.volume_ml,
      r.area_cm2, s.x(), s.y(), s.z());
  say(out, "  degenerate faces %zu, needle faces %zu\n", r.degenerate_faces, r.needle_faces);
  if (mold) print_components(out, r);
  for (const CheckFinding& w : r.warnings) say(out, "  warning: %s\n", w.message.c_str());
  for (const CheckFinding& e : r.errors)
    say(defects, "%s: defect: %s\n", path.c_str(), e.message.c_str());
  if (mold)
    say(out, "%s\n",
        r.valid() ? "valid: the mold mesh can be printed"
                  : "INVALID: fix the defects above (exit 2)");
  else
    say(out, "%s\n",
        r.valid() ? "valid: the mesh can be used for a FlexMold"
                  : "INVALID: fix the defects above (exit 2)");
}

}  // namespace

CheckStageResult run_check_stage(const CheckStageOptions& o) {
  ReadMeshResult read = read_mesh(o.mesh);
  const UnitConversion units =
      convert_to_mm_in_place(read.mesh, o.unit, o.size_mm, read.declared_units);
  MeshCheckOptions options;
  options.find_self_intersections = o.find_self_intersections;
  options.allow_components = o.mold;
  CheckStageResult out;
  out.check = run_mesh_check(read.mesh, options);
  const nlohmann::json json = result_json(out.check, read, units, o.mesh, o.mold);
  out.json = json.dump(2);
  if (!o.json.empty()) write_file_atomically(o.json, json.dump(2) + "\n");
  if (o.report)
    print_text(o.report, o.defects, out.check, read, units, o.mesh, o.mold);
  else
    for (const CheckFinding& e : out.check.errors)
      say(o.defects, "%s: defect: %s\n", o.mesh.c_str(), e.message.c_str());
  return out;
}

}  // namespace flexcast

namespace flexcast::cli {
namespace {

/// The check command's line before it becomes CheckStageOptions.
struct CheckLine {
  std::vector<std::string> meshes;  // positionals: exactly one unless --mold
  std::string mold, units, json_file;
  double size_mm = 0;
  bool json = false, no_self_intersections = false;
};

void add_check_flags(CLI::App& app, CheckLine& l) {
  app.add_option("MESH", l.meshes, "the mesh to check (OBJ, PLY, STL, OFF or 3MF)")->type_name("");
  app.add_option("--mold", l.mold, "check a mold output instead: its pieces are listed")
      ->type_name("FILE");
  add_mesh_scale(app, l.units, l.size_mm,
                 "the file's unit: auto, m, cm or mm (default m; a mold's: mm)");
  app.add_option("-o", l.json_file, "also write the report as JSON to this file")
      ->type_name("report.json");
  app.add_flag("--json", l.json, "the report as JSON on stdout, for programs");
  app.add_flag("--no-self-intersections", l.no_self_intersections,
               "skip the search for faces that cross (the slow part on large meshes)");
}

/// The mesh to check: the positional MESH, or the FILE of --mold (never both).
std::string mesh_path(const CheckLine& l, const std::string& usage) {
  const std::vector<std::string>& given = l.meshes;
  if (!l.mold.empty()) {
    if (!given.empty())
      throw UsageError("--mold " + l.mold + " and " + given.front() +
                       " given; check takes one mesh\n" + usage);
    return l.mold;
  }
  if (given.empty()) throw UsageError("no mesh given\n" + usage);
  if (given.size() > 1)
    throw UsageError(std::to_string(given.size()) + " meshes given (" + given[0] + ", " + given[1] +
                     (given.size() > 2 ? ", ..." : "") + "); check takes one\n" + usage);
  return given.front();
}

}  // namespace

int run_check_command(int argc, char** argv, int first) {
  const auto app = command_app("check", "Validate a mesh (or a mold) for casting.");
  CheckLine l;
  add_check_flags(*app, l);
  parse_command_line(*app, argc, argv, first);
  CheckStageOptions o;
  o.mesh = mesh_path(l, usage_line(*app));
  o.mold = !l.mold.empty();
  // Mold outputs are written in millimetres; an input mesh defaults to metres (DESIGN.md).
  o.unit = parse_length_unit(l.units.empty() ? (o.mold ? "mm" : "m") : l.units);
  o.size_mm = l.size_mm;
  o.find_self_intersections = !l.no_self_intersections;
  o.json = l.json_file;
  o.report = l.json ? nullptr : stdout;
  o.defects = stderr;
  const CheckStageResult result = run_check_stage(o);
  if (l.json) std::cout << result.json << '\n';
  return result.check.valid() ? kExitOk : kExitInvalidMesh;
}

}  // namespace flexcast::cli
