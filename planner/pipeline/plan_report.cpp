#include "planner/pipeline/plan_report.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "planner/errors.h"
#include "planner/io/atomic_file.h"
#include "planner/io/mesh_reader.h"
#include "planner/render/ray_cast_renderer.h"
#include "planner/report/casting_sheet.h"
#include "planner/report/cut_table.h"
#include "planner/report/cut_views.h"
#include "planner/report/extraction_frames.h"
#include "planner/report/pdf_export.h"
#include "planner/report/print_facts.h"
#include "planner/report/svg_plot.h"
#include "planner/report/viewer_scene.h"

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
  return xml_escape(text);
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
  return "(" + fixed(p[0].get<double>()) + ", " + fixed(p[1].get<double>()) + ", " +
         fixed(p[2].get<double>()) + ") mm";
}

IndexedMesh read_stage_mesh(const std::filesystem::path& stl) {
  return read_mesh(stl).mesh;
}

void render_solid(const IndexedMesh& mesh, Rgb colour, const std::filesystem::path& png) {
  write_png(render_face_colours(mesh, std::vector<Rgb>(mesh.triangles.size(), colour)), png);
}

// The gate and the verification (issue 17): both stretches, whether the layout is removable,
// and a mold built from one that is not (moldgen --accept-infeasible).
std::string verification_rows(const nlohmann::json& layout, const nlohmann::json& mold) {
  std::string rows;
  if (layout.value("verified", false))
    rows +=
        row("Maximum stretch verified on a " + value(layout, "verified_edge_mm") + " mm remesh",
            layout.at("verified_max_stretch").is_null() ? "a piece does not come off"
                                                        : value(layout, "verified_max_stretch", 3));
  if (layout.contains("restored_cuts"))
    rows += row("Cuts restored by the verification", value(layout, "restored_cuts"));
  if (layout.contains("tortuosity"))
    rows += row("Cut tortuosity (length / length resampled every 5 mm)",
                value(layout, "tortuosity", 3));
  if (layout.contains("feasible"))
    rows += row("Removable within the limit", layout.value("feasible", false) ? "yes" : "NO");
  if (mold.value("accepted_infeasible", false)) {
    std::string why;
    for (const auto& w : mold.value("infeasible_reasons", nlohmann::json::array()))
      why += (why.empty() ? "" : "; ") + escape(w.get<std::string>());
    rows +=
        row("WARNING",
            "the mold was built from a layout that is not removable (--accept-infeasible): " + why);
  }
  return rows;
}

// The job folder's inputs to the page, read once.
struct ReportInputs {
  std::filesystem::path dir;
  const IndexedMesh& mesh_mm;
  std::string mesh_name;
  nlohmann::json check, layout, mold, recipe;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // mesh frame to casting pose
  double limit = 1.5;
};

Eigen::Matrix3d mold_rotation(const nlohmann::json& mold) {
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  const nlohmann::json& m = mold.value("rotation_to_mold_frame", nlohmann::json());
  if (m.is_array() && m.size() == 3)
    for (int i = 0; i < 3; ++i)
      for (int k = 0; k < 3; ++k) r(i, k) = m[i][k].get<double>();
  return r;
}

std::vector<NumberedCut> numbered_cuts(const nlohmann::json& layout) {
  std::vector<NumberedCut> cuts;
  for (const nlohmann::json& c : layout.value("cuts", nlohmann::json::array())) {
    NumberedCut cut;
    cut.number = c.value("id", static_cast<std::uint32_t>(cuts.size())) + 1;
    for (const auto& p : c.value("points_mm", nlohmann::json::array()))
      cut.points_mm.emplace_back(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
    cuts.push_back(cut);
  }
  return cuts;
}

std::vector<Rgb> piece_colours(const ReportInputs& in) {
  static const Rgb kPalette[] = {{236, 222, 196}, {196, 216, 236}, {236, 200, 206},
                                 {206, 232, 200}, {226, 210, 236}, {240, 226, 170},
                                 {190, 226, 226}, {232, 208, 180}};
  const std::vector<std::int32_t> piece =
      in.layout.value("piece_of_face", std::vector<std::int32_t>{});
  std::vector<Rgb> colours(in.mesh_mm.triangles.size(), kPalette[0]);
  for (std::size_t f = 0; f < colours.size() && f < piece.size(); ++f)
    colours[f] = kPalette[static_cast<std::size_t>(std::max(0, piece[f])) % std::size(kPalette)];
  return colours;
}

// The optimisation's record of cut length against stretch, labelled, with this layout marked.
std::string history_svg(const ReportInputs& in) {
  LinePlot plot;
  plot.title = "Cut optimisation: every accepted merge";
  plot.x_title = "total cut length (mm), falling as cuts are removed";
  plot.y_title = "maximum principal stretch (1 = none)";
  plot.x_decreasing = true;
  plot.limit_y = in.limit;
  plot.limit_label = "limit " + fixed(in.limit, 2) + " (--max-stretch)";
  std::ifstream csv(in.dir / "cut_layout_history.csv");
  std::string line;
  std::getline(csv, line);  // header: step,total_cut_length_mm,max_stretch,pieces,evaluations
  while (std::getline(csv, line)) {
    std::stringstream fields(line);
    std::string step, length, stretch;
    if (!std::getline(fields, step, ',') || !std::getline(fields, length, ',') ||
        !std::getline(fields, stretch, ','))
      continue;
    try {
      plot.points.emplace_back(std::stod(length), std::stod(stretch));
    } catch (const std::exception&) {
      continue;
    }
  }
  if (plot.points.empty()) return "";
  plot.marked_point = static_cast<int>(plot.points.size()) - 1;
  plot.marked_label = "this layout: " + fixed(plot.points.back().x()) + " mm, stretch " +
                      fixed(plot.points.back().y(), 3);
  const std::string svg = svg_line_plot(plot);
  write_file_atomically(in.dir / "cut_layout_history.svg", svg);
  return svg;
}

// The stretch heat map of the layout (two views) with its colour bar.
std::string stretch_svg(const ReportInputs& in) {
  const std::vector<double> stretch = in.layout.value("face_max_stretch", std::vector<double>{});
  if (stretch.size() != in.mesh_mm.triangles.size()) return "";
  RenderOptions ro;
  ro.view_width_px = ro.view_height_px = 380;
  write_png(render_face_colours(in.mesh_mm, stretch_face_colours(stretch, in.limit), ro),
            in.dir / "stretch_map.png");
  const std::string svg =
      svg_heat_map_figure("stretch_map.png", 2 * ro.view_width_px, ro.view_height_px, in.limit,
                          "Maximum stretch of every triangle while the mold is pulled off");
  write_file_atomically(in.dir / "stretch_map.svg", svg);
  return svg;
}

std::string cut_section(const ReportInputs& in) {
  std::ostringstream html;
  const std::vector<CutView> views =
      write_cut_views(in.dir, in.mesh_mm, piece_colours(in), numbered_cuts(in.layout),
                      CutViewOptions{420, in.rotation});
  html << "<h3>Where the cuts are</h3>\n<p>The artefact in the casting pose (as it sits in the "
          "mold and its "
          "support), from four sides and from above; every cut in green with its number, pieces in "
          "pale colours."
          "</p>\n<div class=\"views\">\n";
  for (const CutView& v : views) {
    write_file_atomically(in.dir / ("cuts_" + v.name + ".svg"), v.svg);
    html << "<figure>" << v.svg << "</figure>\n";
  }
  html << "</div>\n<h3>Table of cuts</h3>\n"
       << cut_table_html(cut_rows(in.mesh_mm, in.layout, in.mold),
                         in.mold.value("pegs", std::size_t{0}));
  return html.str();
}

std::string layout_section(const ReportInputs& in) {
  const nlohmann::json& layout = in.layout;
  std::ostringstream html;
  html << "<h2>2. Cut layout</h2>\n<p>The mold is cut open along these cuts to take the cast out; "
          "close them again over the pegs before casting.</p>\n<table>\n"
       << row("Initial patches", value(layout, "initial_patches"))
       << row("Mold pieces", value(layout, "pieces"))
       << row("Cuts", std::to_string(layout.value("cuts", nlohmann::json::array()).size()))
       << row("Total cut length", value(layout, "total_cut_length_mm") + " mm")
       << row("Maximum stretch during extraction", value(layout, "max_stretch", 3) + " (limit " +
                                                       value(layout, "max_stretch_limit", 3) + ")")
       << verification_rows(layout, in.mold) << "</table>\n";
  html << cut_section(in);
  html << "<h3>Stretch</h3>\n<figure>" << stretch_svg(in) << "</figure>\n<figure>"
       << history_svg(in)
       << "</figure>\n<p>Initial patches, before the optimisation merged them:</p>\n"
          "<img src=\"patches.png\" alt=\"initial patches\" class=\"small\">\n";
  return html.str();
}

std::string extraction_section(const ReportInputs& in) {
  const ExtractionFrameOptions options;
  ExtractionFrames frames;
  try {
    frames = write_extraction_frames(in.dir, in.mesh_mm, in.layout, options);
  } catch (const PlannerError& e) {
    return "<h3>Extraction sequence</h3>\n<p class=\"warning\">Not simulated: " + escape(e.what()) +
           "</p>\n";
  }
  if (frames.png_files.empty()) return "";
  const std::string svg = svg_extraction_frames(frames, options.view_px, in.limit);
  write_file_atomically(in.dir / "extraction.svg", svg);
  return "<h3>Extraction sequence</h3>\n<p>Piece " + std::to_string(frames.piece + 1) +
         " (the one that stretches most) pulled off the cast (grey), coloured by the stretch the "
         "layout records "
         "for every triangle (the heat map above). The motion was simulated again for these "
         "pictures on the "
         "full mesh; the stretch that decides the layout is the one in the table.</p>\n<figure>" +
         svg + "</figure>\n";
}

std::vector<ViewerMarker> markers(const ReportInputs& in) {
  std::vector<ViewerMarker> out;
  int vent = 0;
  for (const nlohmann::json& o : in.mold.value("openings", nlohmann::json::array())) {
    ViewerMarker m;
    m.kind = o.value("kind", "vent");
    m.label = m.kind == "pour" ? "pour hole" : "vent " + std::to_string(++vent);
    const nlohmann::json p = o.value("cavity_point_mm", nlohmann::json::array({0, 0, 0}));
    m.point_mm = Eigen::Vector3d(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
    m.top_z_mm = o.value("socket_top_z_mm", m.point_mm.z());
    m.diameter_mm = o.value("hole_diameter_mm", 3.0);
    out.push_back(m);
  }
  return out;
}

// The 3D view; also draws mold.png and support.png from the meshes it reads.
std::string viewer_section(const ReportInputs& in) {
  std::vector<ViewerLayer> layers(3);
  layers[0] = {"artefact", "Artefact (the cast)", "#d9c7a3", 1.0, in.mesh_mm};
  for (Eigen::Vector3d& p : layers[0].mesh_mm.positions) p = in.rotation * p;
  layers[1] = {"mold", "Mold (TPU)", "#e8b860", 0.35, read_stage_mesh(in.dir / "flexmold.stl")};
  layers[2] = {"support", "Support (PLA)", "#7aa0e6", 1.0, read_stage_mesh(in.dir / "support.stl")};
  render_solid(layers[1].mesh_mm, Rgb{235, 200, 120}, in.dir / "mold.png");
  render_solid(layers[2].mesh_mm, Rgb{120, 160, 230}, in.dir / "support.png");
  std::vector<std::vector<Eigen::Vector3d>> cuts;
  for (const NumberedCut& c : numbered_cuts(in.layout)) {
    cuts.emplace_back();
    for (const Eigen::Vector3d& p : c.points_mm) cuts.back().push_back(in.rotation * p);
  }
  const ViewerResult viewer = write_viewer(in.dir, layers, cuts, markers(in));
  return "<h2>The model in 3D</h2>\n<p>Drag to turn, scroll to zoom, right-drag to pan; the boxes "
         "switch layers. "
         "Casting pose: up is up. Large meshes are shown coarsened.</p>\n" +
         viewer_html(viewer);
}

std::string intro(const ReportInputs& in, const PdfExportResult& pdf) {
  std::ostringstream html;
  html << "<h1>FlexMold plan</h1>\n<p>Artefact <code>" << escape(in.mesh_name) << "</code>, "
       << in.mesh_mm.triangles.size()
       << " triangles. Files in this folder: <a href=\"flexmold.stl\">flexmold.stl</a> (print in "
          "TPU 92A, "
          "laser sintering), <a href=\"support.stl\">support.stl</a> and <a "
          "href=\"support.gcode\">support.gcode</a> "
          "(PLA, FDM), <a href=\"recipe.json\">recipe.json</a>, <a "
          "href=\"cut_layout.json\">cut_layout.json</a>, "
          "<a href=\"patches.ply\">patches.ply</a> (opens in MeshLab).</p>\n<p "
          "class=\"sheet\">Casting sheet (one A4 "
          "page for the bench): <a href=\"casting_sheet.html\">casting_sheet.html</a>";
  if (pdf.written)
    html << ", <a href=\"casting_sheet.pdf\">casting_sheet.pdf</a>";
  else
    html << " <span class=\"warning\">(" << escape(pdf.note) << ")</span>";
  html << "</p>\n";
  return html.str();
}

std::string mesh_section(const ReportInputs& in) {
  const nlohmann::json& check = in.check;
  const auto& size = check.at("bbox_mm").at("size");
  std::ostringstream html;
  html << "<h2>1. Input mesh</h2>\n<table>\n"
       << row("Valid for casting", check.value("valid", false) ? "yes" : "NO")
       << row("Size", fixed(size[0].get<double>()) + " × " + fixed(size[1].get<double>()) + " × " +
                          fixed(size[2].get<double>()) + " mm")
       << row("Volume", value(check, "volume_ml") + " ml")
       << row("Area", value(check, "area_cm2") + " cm²") << row("Genus", value(check, "genus"))
       << row("Units", escape(check.at("units").value("note", "")));
  for (const auto& w : check.at("warnings")) html << row("Warning", escape(w.value("message", "")));
  html << "</table>\n";
  return html.str();
}

std::string mold_and_support_sections(const ReportInputs& in) {
  const nlohmann::json& mold = in.mold;
  std::ostringstream html;
  html << "<h2>3. Mold</h2>\n<img src=\"mold.png\" alt=\"mold\">\n<table>\n"
       << row("Shell thickness", value(mold, "shell_thickness_mm") + " mm")
       << row("Voxel size", value(mold, "voxel_mm", 3) + " mm")
       << row("Cavity volume", value(mold, "cavity_volume_ml") + " ml")
       << row("Cast volume (cavity + pour channel + vents)", value(mold, "cast_volume_ml") + " ml")
       << row("Pegs for bands or thread", value(mold, "pegs"))
       << mold_file_rows_html(read_mold_file_facts(in.dir / "flexmold.stl"));
  int vent = 0;
  for (const auto& o : mold.value("openings", nlohmann::json::array()))
    html << row(o.value("kind", "") == "pour"
                    ? "Pour hole P (funnel socket)"
                    : "Air vent V" + std::to_string(++vent) + " (straw socket)",
                point(o.value("cavity_point_mm", nlohmann::json())) + ", Ø " +
                    value(o, "hole_diameter_mm") + " mm");
  html << "</table>\n<h2>4. Support</h2>\n<img src=\"support.png\" alt=\"support\">\n<table>\n"
       << gcode_rows_html(read_gcode_facts(in.dir / "support.gcode")) << "</table>\n";
  return html.str();
}

std::string recipe_section(const ReportInputs& in) {
  const nlohmann::json& recipe = in.recipe;
  const nlohmann::json resin = recipe.value("resin", nlohmann::json::object());
  std::ostringstream html;
  html << "<h2>5. Casting recipe</h2>\n<table>\n"
       << row("Resin", value(resin, "name"))
       << row("Pour volume", value(recipe, "pour_volume_ml") + " ml")
       << row("Part A", value(recipe, "part_a_ml") + " ml = " + value(recipe, "part_a_g") + " g")
       << row("Part B", value(recipe, "part_b_ml") + " ml = " + value(recipe, "part_b_g") + " g")
       << row("Pot life", value(recipe, "pot_life_s", 0) + " s")
       << row("Demold after", value(recipe, "demold_s", 0) + " s");
  if (recipe.contains("tilt")) {
    const auto& t = recipe.at("tilt");
    html << row("Tilt program", value(t, "amplitude_deg") + "° amplitude, " + value(t, "period_s") +
                                    " s period, " + value(t, "duration_s", 0) + " s");
  }
  html << "</table>\n<p>The hand steps (release agent, closing the cuts over the pegs, sealing, "
          "seating the mold, "
          "straws and funnel; seed, sections 3.6–3.7) are on the <a "
          "href=\"casting_sheet.html\">casting sheet</a>.</p>\n";
  return html.str();
}

constexpr const char* kStyle =
    "<style>body{font-family:sans-serif;max-width:1320px;margin:2em auto;color:#222;padding:0 1em}"
    "table{border-collapse:collapse;margin:0.5em 0 1.5em}th,td{border:1px solid #ccc;padding:4px "
    "10px;"
    "text-align:left}th{background:#f3f3f3;font-weight:normal;width:18em}table.cuts th{width:auto}"
    "img{max-width:100%;border:1px solid #ddd;margin:4px 0}img.small{max-width:640px}"
    ".views{display:flex;flex-wrap:wrap;gap:8px}figure{margin:0 0 "
    "1em}svg{max-width:100%;height:auto}"
    ".warning{color:#b00000}#viewer{width:100%;min-height:200px;border:1px solid #ddd}#viewer "
    "canvas{display:block}"
    ".viewer-box{display:flex;gap:1em;align-items:flex-start}#viewer-controls{flex:0 0 "
    "16em}#viewer{flex:1 1 auto}"
    "#viewer-controls label{display:block;margin:4px 0}"
    "@media print{#viewer,#viewer-controls{display:none}}</style>";

}  // namespace

void write_plan_report(const std::filesystem::path& dir, const IndexedMesh& mesh_mm,
                       const std::string& mesh_name) {
  ReportInputs in{dir,
                  mesh_mm,
                  mesh_name,
                  read_json(dir / "check.json"),
                  read_json(dir / "cut_layout.json"),
                  read_json(dir / "flexmold.json"),
                  read_json(dir / "recipe.json")};
  in.rotation = mold_rotation(in.mold);
  in.limit = in.layout.value("max_stretch_limit", 1.5);
  const std::string name = std::filesystem::path(mesh_name).stem().string();
  write_file_atomically(dir / "casting_sheet.html", casting_sheet_html(name, in.recipe, in.mold));
  const PdfExportResult pdf = print_to_pdf(dir / "casting_sheet.html", dir / "casting_sheet.pdf");
  if (!pdf.written) std::fprintf(stderr, "flexmold plan: %s\n", pdf.note.c_str());

  std::ostringstream html;
  html << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>FlexMold plan: "
       << escape(mesh_name) << "</title>\n"
       << kStyle << "</head><body>\n";
  html << intro(in, pdf) << viewer_section(in) << mesh_section(in) << layout_section(in)
       << extraction_section(in) << mold_and_support_sections(in) << recipe_section(in)
       << "</body></html>\n";
  write_file_atomically(dir / "report.html", html.str());
}

}  // namespace flexcast
