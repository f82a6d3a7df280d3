#include "planner/report/casting_sheet.h"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "planner/report/svg_plot.h"

namespace flexcast {
namespace {

std::string fixed(const nlohmann::json& j, const char* key, int digits = 1) {
  if (!j.contains(key) || !j.at(key).is_number()) return "–";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, j.at(key).get<double>());
  return buf;
}

std::string row(const std::string& name, const std::string& value) {
  return "<tr><th>" + name + "</th><td>" + value + "</td></tr>\n";
}

std::string ratio(const nlohmann::json& resin, const char* key) {
  if (!resin.contains(key) || !resin.at(key).is_array() || resin.at(key).size() != 2) return "–";
  const auto& r = resin.at(key);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g A : %g B", r[0].get<double>(), r[1].get<double>());
  return buf;
}

std::string resin_rows(const nlohmann::json& recipe) {
  const nlohmann::json resin = recipe.value("resin", nlohmann::json::object());
  std::string s = row("Resin", xml_escape(resin.value("name", "–")) + " (" +
                                   xml_escape(resin.value("maker", "")) + ")");
  s += row("Mix ratio", ratio(resin, "mix_ratio_by_volume") + " by volume, " +
                            ratio(resin, "mix_ratio_by_weight") + " by weight");
  s += row("Part A", "<b>" + fixed(recipe, "part_a_ml") + " ml</b> = <b>" +
                         fixed(recipe, "part_a_g") + " g</b>");
  s += row("Part B", "<b>" + fixed(recipe, "part_b_ml") + " ml</b> = <b>" +
                         fixed(recipe, "part_b_g") + " g</b>");
  s += row("Cup volume (hand mix)", fixed(recipe, "pour_volume_ml") + " ml, cavity " +
                                        fixed(recipe, "cavity_volume_ml") +
                                        " ml + pour channel + vents + waste");
  if (recipe.contains("dispense"))
    s += row("Shot volume (meter-mix pump)",
             fixed(recipe.at("dispense"), "shot_volume_ml") + " ml at " +
                 fixed(recipe.at("dispense"), "flow_ml_s") + " ml/s");
  s += row("Mix, then pour", fixed(recipe, "mixing_s", 0) + " s mixing, pour takes about " +
                                 fixed(recipe, "pour_s", 0) + " s");
  s += row("Pot life", "<b>" + fixed(recipe, "pot_life_s", 0) + " s</b> from the start of mixing");
  char demold[64];
  std::snprintf(demold, sizeof demold, "<b>%.0f s</b> (%.0f min)", recipe.value("demold_s", 0.0),
                recipe.value("demold_s", 0.0) / 60);
  s += row("Demold after", demold);
  if (recipe.contains("tilt")) {
    const nlohmann::json& t = recipe.at("tilt");
    s += row("Tilt program", "±" + fixed(t, "amplitude_deg") + "° every " + fixed(t, "period_s") +
                                 " s, from " + fixed(t, "start_s", 0) + " s for " +
                                 fixed(t, "duration_s", 0) + " s (times from the start of mixing)");
  }
  return s;
}

// The pour hole and every vent, with the straw a vent needs: its top above the funnel's rim.
std::string opening_rows(const nlohmann::json& mold) {
  const nlohmann::json openings = mold.value("openings", nlohmann::json::array());
  double pour_top = -1e300;
  for (const nlohmann::json& o : openings)
    if (o.value("kind", "") == "pour") pour_top = o.value("socket_top_z_mm", 0.0);
  std::string s;
  int vent = 0;
  for (const nlohmann::json& o : openings) {
    const bool pour = o.value("kind", "") == "pour";
    char buf[256];
    if (pour)
      std::snprintf(buf, sizeof buf, "Ø %.1f mm hole, socket Ø %.1f mm: fix the funnel",
                    o.value("hole_diameter_mm", 0.0), o.value("socket_diameter_mm", 0.0));
    else
      std::snprintf(
          buf, sizeof buf,
          "Ø %.1f mm hole, socket Ø %.1f mm: a straw whose top stands above the funnel's rim "
          "(its socket is %.0f mm below the pour socket's top)",
          o.value("hole_diameter_mm", 0.0), o.value("socket_diameter_mm", 0.0),
          std::max(0.0, pour_top - o.value("socket_top_z_mm", 0.0)));
    s += row(pour ? "Pour hole (P)" : "Vent V" + std::to_string(++vent), buf);
  }
  return s;
}

std::string steps() {
  const char* items[] = {
      "Read the safety data sheets of the resin, the release agent and the silicone.",
      "Coat the inner surface of the mold with release agent (mandatory with urethane resins).",
      "Close every cut with nylon or cotton thread over the pegs on both sides, cross-stitch "
      "pattern "
      "(rubber bands only for gypsum: curing resin heats and breaks them).",
      "Seal every cut watertight with a layer of viscous silicone (Dragon Skin 10 VERY FAST), "
      "carefully.",
      "Seat the sealed mold in its printed support.",
      "Fix a thin straw on every vent, its top higher than the pour hole, and the funnel on the "
      "pour hole "
      "(two-part silicone rubber or play dough).",
      "Weigh or measure parts A and B as above; mix; pour within the pot life.",
      "Run the tilt program so trapped bubbles leave through the vents.",
      "After the demold time: remove the sealing, open the cuts, take the replica out; check and "
      "log it."};
  std::string s = "<ol class=\"steps\">\n";
  for (const char* item : items)
    s += "<li><label><input type=\"checkbox\"> " + xml_escape(item) + "</label></li>\n";
  return s + "</ol>\n";
}

constexpr const char* kStyle =
    "<style>@page{size:A4;margin:12mm}*{box-sizing:border-box}body{font-family:sans-serif;font-"
    "size:10pt;"
    "color:#111;max-width:186mm;margin:0 auto}h1{font-size:15pt;margin:0 0 "
    "2mm}h2{font-size:11pt;margin:3mm 0 1mm;"
    "border-bottom:1px solid #999}table{border-collapse:collapse;width:100%}th,td{border:1px solid "
    "#bbb;"
    "padding:1.2mm "
    "2mm;text-align:left;vertical-align:top}th{width:48mm;background:#f2f2f2;font-weight:normal}"
    ".steps{margin:1mm 0;padding-left:6mm}.steps li{margin:0.8mm 0}.fill "
    "td{height:8mm}.small{font-size:8pt;"
    "color:#444}@media screen{body{margin:8mm auto}}</style>\n";

}  // namespace

std::string casting_sheet_html(const std::string& name, const nlohmann::json& recipe,
                               const nlohmann::json& mold) {
  std::string html =
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>Casting sheet: " +
      xml_escape(name) + "</title>\n" + kStyle + "</head><body>\n";
  html += "<h1>Casting sheet: " + xml_escape(name) + "</h1>\n";
  html += "<h2>Resin</h2>\n<table>\n" + resin_rows(recipe) + "</table>\n";
  html += "<h2>Pour hole and vents</h2>\n<table>\n" + opening_rows(mold) + "</table>\n";
  html += "<h2>Steps (seed, sections 3.6–3.7)</h2>\n" + steps();
  html +=
      "<h2>Record</h2>\n<table class=\"fill\">\n<tr><th>Batch "
      "number</th><td></td></tr>\n<tr><th>Operator</th>"
      "<td></td></tr>\n<tr><th>Date, start of mixing</th><td></td></tr>\n<tr><th>Resin lot A / "
      "B</th><td></td></tr>\n"
      "<tr><th>Notes</th><td></td></tr>\n</table>\n";
  html += "<p class=\"small\">" +
          xml_escape(recipe.value("resin", nlohmann::json::object()).value("source", "")) +
          "</p>\n</body></html>\n";
  return html;
}

}  // namespace flexcast
