#include "plan/plan_report.h"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "errors.h"
#include "io/mesh_reader.h"
#include "render/ray_cast_renderer.h"
#include "support/prusa_slicer.h"

namespace flexcast {
namespace {

nlohmann::json read_json(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw IoError(path.string() + ": cannot read stage output: " + std::strerror(errno));
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw IoError(path.string() + ": malformed stage output: " + e.what());
  }
}

std::string escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else if (c == '"') out += "&quot;";
    else out += c;
  }
  return out;
}

std::string fixed(double v, int digits = 1) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

std::string value(const nlohmann::json& j, const char* key, int digits = 1) {
  if (!j.contains(key)) return "–";
  const auto& v = j.at(key);
  if (v.is_number_float()) return fixed(v.get<double>(), digits);
  if (v.is_string()) return escape(v.get<std::string>());
  return escape(v.dump());
}

std::string row(const std::string& name, const std::string& v) {
  return "<tr><th>" + name + "</th><td>" + v + "</td></tr>\n";
}

std::string point(const nlohmann::json& p) {
  if (!p.is_array() || p.size() != 3) return "–";
  return "(" + fixed(p[0].get<double>()) + ", " + fixed(p[1].get<double>()) + ", " + fixed(p[2].get<double>()) + ") mm";
}

/// The slicer's print-time estimate, for the page.
std::string print_time(const std::filesystem::path& gcode) {
  const std::string text = print_time_estimate(gcode);
  return text.empty() ? "–" : escape(text);
}

void render_solid(const std::filesystem::path& stl, Rgb colour, const std::filesystem::path& png) {
  const ReadMeshResult read = read_mesh(stl);
  write_png(render_face_colours(read.mesh, std::vector<Rgb>(read.mesh.triangles.size(), colour)), png);
}

}  // namespace

void write_plan_report(const std::filesystem::path& dir, const IndexedMesh& mesh_mm, const std::string& mesh_name) {
  const nlohmann::json check = read_json(dir / "check.json");
  const nlohmann::json layout = read_json(dir / "cut_layout.json");
  const nlohmann::json mold = read_json(dir / "flexmold.json");
  const nlohmann::json recipe = read_json(dir / "recipe.json");
  render_solid(dir / "flexmold.stl", Rgb{235, 200, 120}, dir / "mold.png");
  render_solid(dir / "support.stl", Rgb{120, 160, 230}, dir / "support.png");

  std::ostringstream html;
  html << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>FlexMold plan: "
       << escape(mesh_name)
       << "</title>\n<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222}"
          "table{border-collapse:collapse;margin:0.5em 0 1.5em}th,td{border:1px solid #ccc;padding:4px 10px;"
          "text-align:left}th{background:#f3f3f3;font-weight:normal;width:18em}img{max-width:100%;"
          "border:1px solid #ddd;margin:4px 0}</style></head><body>\n";
  html << "<h1>FlexMold plan</h1>\n<p>Artefact <code>" << escape(mesh_name) << "</code>, " << mesh_mm.triangles.size()
       << " triangles. Files in this folder: <a href=\"flexmold.stl\">flexmold.stl</a> (print in TPU 92A, "
          "laser sintering), <a href=\"support.stl\">support.stl</a> and <a href=\"support.gcode\">support.gcode</a> "
          "(PLA, FDM), <a href=\"recipe.json\">recipe.json</a>, <a href=\"cut_layout.json\">cut_layout.json</a>, "
          "<a href=\"patches.ply\">patches.ply</a> (opens in MeshLab).</p>\n";

  const auto& size = check.at("bbox_mm").at("size");
  html << "<h2>1. Input mesh</h2>\n<table>\n"
       << row("Valid for casting", check.value("valid", false) ? "yes" : "NO")
       << row("Size", fixed(size[0].get<double>()) + " × " + fixed(size[1].get<double>()) + " × " +
                          fixed(size[2].get<double>()) + " mm")
       << row("Volume", value(check, "volume_ml") + " ml") << row("Area", value(check, "area_cm2") + " cm²")
       << row("Genus", value(check, "genus")) << row("Units", escape(check.at("units").value("note", "")));
  for (const auto& w : check.at("warnings")) html << row("Warning", escape(w.value("message", "")));
  html << "</table>\n";

  html << "<h2>2. Cut layout</h2>\n<p>Initial patches (left) and the optimised cuts in green (right): the "
          "mold is cut open along them to take the cast out.</p>\n<img src=\"patches.png\" alt=\"initial patches\">"
          "\n<img src=\"cut_layout.png\" alt=\"cut layout\">\n<table>\n"
       << row("Initial patches", value(layout, "initial_patches")) << row("Mold pieces", value(layout, "pieces"))
       << row("Cuts", std::to_string(layout.at("cuts").size()))
       << row("Total cut length", value(layout, "total_cut_length_mm") + " mm")
       << row("Maximum stretch during extraction",
              value(layout, "max_stretch", 3) + " (limit " + value(layout, "max_stretch_limit", 3) + ")")
       << "</table>\n<p>Maximum stretch of every triangle while the mold is pulled off (blue: none, red: at the "
          "limit) and the optimisation's record of cut length against stretch (the red line is the limit; "
          "cut length falls to the right).</p>\n<img src=\"stretch.png\" alt=\"stretch\">\n"
          "<img src=\"cut_layout_history.png\" alt=\"cut length against stretch\">\n";

  html << "<h2>3. Mold</h2>\n<img src=\"mold.png\" alt=\"mold\">\n<table>\n"
       << row("Shell thickness", value(mold, "shell_thickness_mm") + " mm")
       << row("Voxel size", value(mold, "voxel_mm", 3) + " mm")
       << row("Cavity volume", value(mold, "cavity_volume_ml") + " ml")
       << row("Cast volume (cavity + pour channel + vents)", value(mold, "cast_volume_ml") + " ml")
       << row("Pegs for bands or thread", value(mold, "pegs"));
  if (mold.contains("openings"))
    for (const auto& o : mold.at("openings"))
      html << row(o.value("pour", false) ? "Pour hole (funnel socket)" : "Air vent (straw socket)",
                  point(o.value("cavity_point_mm", nlohmann::json())));
  html << "</table>\n";

  html << "<h2>4. Support</h2>\n<img src=\"support.png\" alt=\"support\">\n<table>\n"
       << row("Estimated print time (PrusaSlicer)", print_time(dir / "support.gcode")) << "</table>\n";

  const nlohmann::json resin = recipe.value("resin", nlohmann::json::object());
  html << "<h2>5. Casting recipe</h2>\n<table>\n" << row("Resin", value(resin, "name"))
       << row("Pour volume", value(recipe, "pour_volume_ml") + " ml")
       << row("Part A", value(recipe, "part_a_ml") + " ml = " + value(recipe, "part_a_g") + " g")
       << row("Part B", value(recipe, "part_b_ml") + " ml = " + value(recipe, "part_b_g") + " g")
       << row("Pot life", value(recipe, "pot_life_s", 0) + " s") << row("Demold after", value(recipe, "demold_s", 0) + " s");
  if (recipe.contains("tilt")) {
    const auto& t = recipe.at("tilt");
    html << row("Tilt program", value(t, "amplitude_deg") + "° amplitude, " + value(t, "period_s") + " s period, " +
                                    value(t, "duration_s", 0) + " s");
  }
  html << "</table>\n<p>Before casting: coat the inside with release agent, close the cuts with thread over "
          "the pegs (cross-stitch), seal them with silicone, fix the funnel and straws (taller than the "
          "funnel) and set the mold in its support (seed, sections 3.6–3.7).</p>\n</body></html>\n";

  const std::filesystem::path path = dir / "report.html", temporary = dir / "report.html.partial";
  {
    std::ofstream out(temporary, std::ios::trunc);
    out << html.str();
    if (!out) throw IoError(path.string() + ": cannot write the report");
  }
  std::filesystem::rename(temporary, path);
}

}  // namespace flexcast
