#include "planner/recipe/casting_recipe.h"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "planner/errors.h"
#include "planner/io/atomic_file.h"

namespace flexcast {

CastingRecipe plan_recipe(const MoldSummary& mold, const ResinLibrary& library,
                          const RecipeOptions& options) {
  if (!(options.waste_fraction >= 0 && options.waste_fraction < 1))
    throw UsageError("--waste must be in [0, 1), got " + std::to_string(options.waste_fraction));
  if (!(options.pour_rate_ml_per_s > 0) || !(options.tilt_period_s > 0))
    throw UsageError("pour rate and tilt period must be positive");
  if (!(options.pot_life_margin >= 0 && options.pot_life_margin < 1))
    throw UsageError("pot-life margin must be in [0, 1)");
  if (!(options.pour_channel_overfill >= 0))
    throw UsageError("pour-channel overfill must be >= 0, got " +
                     std::to_string(options.pour_channel_overfill));
  if (!(mold.cavity_volume_ml > 0)) throw UsageError("the mold summary has no cavity volume");
  CastingRecipe r;
  r.resin = library.find(options.resin);
  r.cavity_volume_ml = mold.cavity_volume_ml;
  r.pour_channel_volume_ml = mold.pour_channel_volume_ml;
  r.vent_volume_ml = mold.vent_volume_ml;
  r.waste_fraction = options.waste_fraction;
  r.pour_volume_ml =
      (r.cavity_volume_ml + r.pour_channel_volume_ml + r.vent_volume_ml) * (1 + r.waste_fraction);
  const Resin& m = r.resin;
  const double va = m.ratio_volume_a / (m.ratio_volume_a + m.ratio_volume_b);
  r.part_a_ml = r.pour_volume_ml * va;
  r.part_b_ml = r.pour_volume_ml - r.part_a_ml;
  r.part_a_g = r.part_a_ml * m.density_a_g_per_ml;
  r.part_b_g = r.part_b_ml * m.density_b_g_per_ml;
  r.pour_s = r.pour_volume_ml / options.pour_rate_ml_per_s;
  if (m.metered_by_volume) {
    r.dispense.possible = true;
    r.dispense.shot_volume_ml = r.cavity_volume_ml + r.vent_volume_ml +
                                r.pour_channel_volume_ml * (1 + options.pour_channel_overfill);
    r.dispense.ratio_a = m.ratio_volume_a;
    r.dispense.ratio_b = m.ratio_volume_b;
    r.dispense.flow_ml_s = options.pour_rate_ml_per_s;
  }

  r.tilt.amplitude_deg = options.tilt_amplitude_deg > 0
                             ? options.tilt_amplitude_deg
                             : (mold.shaking_angle_deg > 0 ? mold.shaking_angle_deg : 10.0);
  r.tilt.period_s = options.tilt_period_s;
  r.tilt.start_s = m.mixing_s + r.pour_s;
  const double end_s = m.pot_life_s * (1 - options.pot_life_margin);
  const double periods = std::floor((end_s - r.tilt.start_s) / r.tilt.period_s);
  if (periods < 1) {
    char why[320];
    std::snprintf(
        why, sizeof why,
        "%s's pot life of %.0f s leaves no time to tilt: mixing %.0f s and pouring %.0f ml at %.1f "
        "ml/s "
        "end at %.0f s, past %.0f s (pot life less its %.0f %% margin); choose a slower resin",
        m.name.c_str(), m.pot_life_s, m.mixing_s, r.pour_volume_ml, options.pour_rate_ml_per_s,
        r.tilt.start_s, end_s, 100 * options.pot_life_margin);
    throw UsageError(why);
  }
  r.tilt.duration_s = periods * r.tilt.period_s;
  r.orientation_up = mold.orientation_up;
  for (const MoldOpening& o : mold.openings) {
    if (o.pour)
      r.pour_hole_mm = o.cavity_point_mm;
    else
      r.vents_mm.push_back(o.cavity_point_mm);
  }
  return r;
}

void write_recipe_json(const CastingRecipe& r, const std::filesystem::path& path) {
  auto vec = [](const Eigen::Vector3d& v) { return nlohmann::json{v.x(), v.y(), v.z()}; };
  nlohmann::json vents = nlohmann::json::array();
  for (const Eigen::Vector3d& v : r.vents_mm) vents.push_back(vec(v));
  const Resin& m = r.resin;
  const nlohmann::json doc = {
      {"format", "flexcast.recipe/1"},
      {"cavity_volume_ml", r.cavity_volume_ml},
      {"pour_channel_volume_ml", r.pour_channel_volume_ml},
      {"vent_volume_ml", r.vent_volume_ml},
      {"waste_fraction", r.waste_fraction},
      {"pour_volume_ml", r.pour_volume_ml},
      {"resin",
       {{"name", m.name},
        {"maker", m.maker},
        {"kind", m.kind},
        {"part_a", m.part_a},
        {"part_b", m.part_b},
        {"mix_ratio_by_volume", {m.ratio_volume_a, m.ratio_volume_b}},
        {"mix_ratio_by_weight", {m.ratio_weight_a, m.ratio_weight_b}},
        {"density_g_per_ml", m.mixed_density_g_per_ml},
        {"source", m.source}}},
      {"part_a_ml", r.part_a_ml},
      {"part_b_ml", r.part_b_ml},
      {"part_a_g", r.part_a_g},
      {"part_b_g", r.part_b_g},
      {"mixing_s", m.mixing_s},
      {"pour_s", r.pour_s},
      {"pot_life_s", m.pot_life_s},
      {"demold_s", m.demold_s},
      {"tilt",
       {{"amplitude_deg", r.tilt.amplitude_deg},
        {"period_s", r.tilt.period_s},
        {"start_s", r.tilt.start_s},
        {"duration_s", r.tilt.duration_s}}},
      {"dispense", r.dispense.possible
                       ? nlohmann::json{{"shot_volume_ml", r.dispense.shot_volume_ml},
                                        {"ratio_a", r.dispense.ratio_a},
                                        {"ratio_b", r.dispense.ratio_b},
                                        {"flow_ml_s", r.dispense.flow_ml_s}}
                       : nlohmann::json(nullptr)},
      {"orientation_up", vec(r.orientation_up)},
      {"pour_hole_mm", vec(r.pour_hole_mm)},
      {"vents_mm", vents},
      {"frame", "pour_hole_mm and vents_mm are in the mold file's frame (casting up = +z)"},
  };
  write_file_atomically(path, doc.dump(2) + '\n');
}

}  // namespace flexcast
