// The report's parts as a technician relies on them: plots that say what they show (axis
// titles with units, tick values, the labelled limit, this layout marked), a colour bar with
// values and the limit, cuts drawn only where they can be seen, the right pieces on both sides
// of a cut, a viewer mesh within its budget, and a casting sheet with every number and step.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <stdlib.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>

#include "planner/render/ray_cast_renderer.h"
#include "planner/report/casting_sheet.h"
#include "planner/report/cut_table.h"
#include "planner/report/svg_plot.h"
#include "planner/report/viewer_mesh.h"
#include "tests/planner/helpers/test_meshes.h"

namespace flexcast {
namespace {

using ::testing::HasSubstr;

// Every <text> of an SVG document, unescaped enough for these words.
std::vector<std::string> svg_texts(const std::string& svg) {
  std::vector<std::string> out;
  const std::regex text("<text[^>]*>([^<]*)</text>");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), text); it != std::sregex_iterator();
       ++it)
    out.push_back((*it)[1]);
  return out;
}

bool has_text(const std::vector<std::string>& texts, const std::string& wanted) {
  return std::find(texts.begin(), texts.end(), wanted) != texts.end();
}

TEST(ReportPlot, NiceTicksCoverTheRangeAtARoundStep) {
  const std::vector<double> t = nice_ticks(190.6, 789.4, 8);
  ASSERT_GE(t.size(), 4u);
  EXPECT_DOUBLE_EQ(t[1] - t[0], 100.0);
  EXPECT_DOUBLE_EQ(t.front(), 200.0);
  EXPECT_DOUBLE_EQ(t.back(), 700.0);
  const std::vector<double> s = nice_ticks(1.0, 1.5, 5);
  EXPECT_NEAR(s[1] - s[0], 0.1, 1e-12);
  EXPECT_EQ(nice_ticks(2.0, 2.0).size(), 5u) << "a flat range is widened, not left without ticks";
}

TEST(ReportPlot, HistoryPlotCarriesTitlesTicksLimitAndTheMarkedLayout) {
  LinePlot p;
  p.x_title = "total cut length (mm)";
  p.y_title = "maximum principal stretch";
  p.points = {{789.4, 1.07}, {500.0, 1.14}, {190.6, 1.43}};
  p.x_decreasing = true;
  p.limit_y = 1.5;
  p.limit_label = "limit 1.50";
  p.marked_point = 2;
  p.marked_label = "this layout";
  const std::string svg = svg_line_plot(p);
  const std::vector<std::string> texts = svg_texts(svg);
  EXPECT_TRUE(has_text(texts, "total cut length (mm)"));
  EXPECT_TRUE(has_text(texts, "maximum principal stretch"));
  EXPECT_TRUE(has_text(texts, "limit 1.50"));
  EXPECT_TRUE(has_text(texts, "this layout"));
  EXPECT_TRUE(has_text(texts, "200") && has_text(texts, "700")) << "x tick values";
  EXPECT_TRUE(has_text(texts, "1.5") || has_text(texts, "1.50")) << "y tick values";
  // x decreases to the right: the tick 700 is left of the tick 200.
  std::smatch a, b;
  ASSERT_TRUE(std::regex_search(svg, a, std::regex("<text x=\"([0-9.]+)\"[^>]*>700</text>")));
  ASSERT_TRUE(std::regex_search(svg, b, std::regex("<text x=\"([0-9.]+)\"[^>]*>200</text>")));
  EXPECT_LT(std::stod(a[1]), std::stod(b[1]));
  EXPECT_THAT(svg, HasSubstr("class=\"marked\""));
}

TEST(ReportPlot, NonFiniteStretchIsSkippedNotDrawn) {
  LinePlot p;
  p.points = {{100, 1.1}, {90, std::numeric_limits<double>::infinity()}, {80, 1.2}};
  const std::string svg = svg_line_plot(p);
  EXPECT_THAT(svg, ::testing::Not(HasSubstr("inf")));
  EXPECT_THAT(svg, ::testing::Not(HasSubstr("nan")));
}

TEST(ReportPlot, HeatMapHasAColourBarWithValuesAndTheLimit) {
  const std::string svg = svg_heat_map_figure("stretch_map.png", 400, 200, 1.2, "stretch");
  const std::vector<std::string> texts = svg_texts(svg);
  EXPECT_TRUE(has_text(texts, "limit 1.20"));
  EXPECT_TRUE(has_text(texts, "1.00"));
  EXPECT_TRUE(has_text(texts, "1.10"));
  EXPECT_TRUE(has_text(texts, "over the limit"));
  EXPECT_TRUE(has_text(texts, "maximum principal stretch (1 = unstretched)"));
  EXPECT_THAT(svg, HasSubstr("href=\"stretch_map.png\""));
}

TEST(ReportRender, ProjectionAndDepthTellVisibleFromHiddenPoints) {
  const IndexedMesh cube = testing::make_cube(10.0);
  RenderOptions options;
  options.view_width_px = options.view_height_px = 100;
  options.view_directions = {{0, 0, -1}};
  options.up = {0, 1, 0};
  const RenderedViews r =
      render_views(cube, std::vector<Rgb>(cube.triangles.size(), Rgb{200, 0, 0}), options);
  const Eigen::Vector3d top(5, 5, 10), bottom(5, 5, 0);
  const Eigen::Vector3d q = r.cameras[0].project(top);
  EXPECT_NEAR(q.x(), 50, 0.6);
  EXPECT_NEAR(q.y(), 50, 0.6);
  EXPECT_TRUE(r.visible(0, top, 0.1));
  EXPECT_FALSE(r.visible(0, bottom, 0.1)) << "the bottom face is behind the top";
  // +x on the image is the camera's right: a point at larger x lands right of the centre.
  EXPECT_GT(r.cameras[0].project({9, 5, 10}).x(), q.x());
}

TEST(ReportCuts, RowsNameThePiecesOnBothSidesAndThePegs) {
  // A cube whose top two faces are piece 1, the rest piece 0; a cut along the top face's
  // diagonal is a slit in piece 1, a cut along a top edge separates 0 and 1.
  const IndexedMesh cube = testing::make_cube(10.0);
  std::vector<std::int32_t> piece(cube.triangles.size(), 0);
  piece[2] = piece[3] = 1;
  const Triangle& a = cube.triangles[2];
  const Triangle& b = cube.triangles[3];
  std::vector<std::uint32_t> shared;
  for (std::uint32_t v : a)
    if (std::find(b.begin(), b.end(), v) != b.end()) shared.push_back(v);
  ASSERT_EQ(shared.size(), 2u);
  std::uint32_t outer = a[0] != shared[0] && a[0] != shared[1]   ? a[0]
                        : a[1] != shared[0] && a[1] != shared[1] ? a[1]
                                                                 : a[2];
  nlohmann::json layout = {
      {"piece_of_face", piece},
      {"cuts",
       {{{"id", 0}, {"length_mm", 14.1}, {"vertices", shared}, {"patches", {3, 4}}},
        {{"id", 1}, {"length_mm", 10.0}, {"vertices", {shared[0], outer}}}}}};
  const nlohmann::json mold = {{"cuts", {{{"id", 0}, {"pegs", 2}}, {{"id", 1}, {"pegs", 0}}}}};
  const std::vector<CutRow> rows = cut_rows(cube, layout, mold);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].number, 1u);
  EXPECT_EQ(rows[0].pieces, (std::vector<std::int32_t>{1}));
  EXPECT_EQ(rows[0].pegs, 2);
  EXPECT_EQ(rows[1].pieces, (std::vector<std::int32_t>{0, 1}));
  const std::string html = cut_table_html(rows, 2);
  EXPECT_THAT(html, HasSubstr("slit in piece 2 (patches 3 | 4)"));
  EXPECT_THAT(html, HasSubstr("pieces 1 and 2"));
  EXPECT_THAT(html, HasSubstr("<td>14.1</td>"));
  EXPECT_THAT(cut_table_html(cut_rows(cube, layout, nlohmann::json::object()), 5),
              HasSubstr("5 on the mold"))
      << "without pegs per cut the total is still given";
}

TEST(ReportViewer, DecimationMeetsTheBudgetAndKeepsTheShape) {
  const IndexedMesh sphere = testing::make_icosphere(30.0, 5);  // 20480 triangles
  const IndexedMesh small = decimate_for_viewer(sphere, 2000);
  EXPECT_LE(small.triangles.size(), 2000u);
  EXPECT_GT(small.triangles.size(), 200u) << "not collapsed to nothing";
  const BoundingBox a = bounding_box(sphere), b = bounding_box(small);
  EXPECT_LT((a.size() - b.size()).cwiseAbs().maxCoeff(), 0.1 * a.size().maxCoeff());
  for (const Triangle& t : small.triangles)
    for (std::uint32_t v : t) ASSERT_LT(v, small.positions.size());
  EXPECT_EQ(decimate_for_viewer(sphere, 30000).triangles.size(), sphere.triangles.size())
      << "small meshes stay";
}

TEST(ReportSheet, CastingSheetHasEveryNumberAStepListAndTheRecordFields) {
  const nlohmann::json recipe = nlohmann::json::parse(R"({
    "resin": {"name": "Smooth-Cast 300", "maker": "Smooth-On", "mix_ratio_by_volume": [1, 1],
              "mix_ratio_by_weight": [100, 90], "source": "technical bulletin"},
    "part_a_ml": 17.77, "part_b_ml": 17.77, "part_a_g": 19.64, "part_b_g": 17.68, "pour_volume_ml": 35.54,
    "cavity_volume_ml": 30.61, "mixing_s": 30, "pour_s": 7.1, "pot_life_s": 180, "demold_s": 600,
    "dispense": {"shot_volume_ml": 32.56, "flow_ml_s": 5},
    "tilt": {"amplitude_deg": 10, "period_s": 4, "start_s": 37.1, "duration_s": 104}})");
  const nlohmann::json mold = nlohmann::json::parse(R"({"openings": [
    {"kind": "pour", "hole_diameter_mm": 8, "socket_diameter_mm": 12.4, "socket_top_z_mm": 31.5},
    {"kind": "vent", "hole_diameter_mm": 3, "socket_diameter_mm": 6.3, "socket_top_z_mm": 21.5}]})");
  const std::string html = casting_sheet_html("spot", recipe, mold);
  for (const char* wanted : {"Smooth-Cast 300",
                             "17.8 ml",
                             "19.6 g",
                             "17.7 g",
                             "35.5 ml",
                             "32.6 ml",
                             "1 A : 1 B by volume",
                             "100 A : 90 B by weight",
                             "±10.0° every 4.0 s",
                             "180 s",
                             "600 s",
                             "Pour hole (P)",
                             "Vent V1",
                             "10 mm below",
                             "release agent",
                             "pegs",
                             "silicone",
                             "support",
                             "straw",
                             "funnel",
                             "Batch number",
                             "Operator",
                             "size:A4"})
    EXPECT_THAT(html, HasSubstr(wanted)) << wanted;
  std::size_t boxes = 0;
  for (std::size_t at = html.find("type=\"checkbox\""); at != std::string::npos;
       at = html.find("type=\"checkbox\"", at + 1))
    ++boxes;
  EXPECT_GE(boxes, 8u);
}

}  // namespace
}  // namespace flexcast
