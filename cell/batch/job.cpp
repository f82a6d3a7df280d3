#include "cell/batch/job.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "drivers/printer/gcode_job.h"

namespace flexcast::cell {
namespace {

// Reads a positive number at `key` of `object`; throws the key name when it is wrong.
double positive(const nlohmann::json& object, const char* key, const std::string& prefix) {
  if (!object.contains(key) || !object.at(key).is_number() || !(object.at(key).get<double>() > 0))
    throw std::string(prefix + key + ": must be a positive number");
  return object.at(key).get<double>();
}

// The dispense block, or the pump's dose from the cast volumes and the resin's volume ratio.
void read_dispense(const nlohmann::json& doc, CastingRecipe& r) {
  if (doc.contains("dispense") && doc.at("dispense").is_null())
    throw std::string(
        "dispense: null: the material is weighed, not metered by volume; the "
        "dispenser cannot pour it (choose a two-part resin)");
  if (doc.contains("dispense")) {
    const nlohmann::json& d = doc.at("dispense");
    r.shot_volume_ml = positive(d, "shot_volume_ml", "dispense.");
    r.ratio_a = positive(d, "ratio_a", "dispense.");
    r.ratio_b = positive(d, "ratio_b", "dispense.");
    r.flow_ml_s = positive(d, "flow_ml_s", "dispense.");
    return;
  }
  r.shot_volume_ml = positive(doc, "cavity_volume_ml", "") +
                     doc.value("pour_channel_volume_ml", 0.0) + doc.value("vent_volume_ml", 0.0);
  const nlohmann::json ratio = doc.at("resin").value("mix_ratio_by_volume", nlohmann::json());
  if (!ratio.is_array() || ratio.size() != 2 || !(ratio[0].get<double>() > 0) ||
      !(ratio[1].get<double>() > 0)) {
    throw std::string("resin.mix_ratio_by_volume: must be two positive numbers (or give dispense)");
  }
  r.ratio_a = ratio[0].get<double>();
  r.ratio_b = ratio[1].get<double>();
}

}  // namespace

std::string parse_recipe(const std::string& json_text, CastingRecipe& recipe) {
  const nlohmann::json doc = nlohmann::json::parse(json_text, nullptr, false);
  if (doc.is_discarded() || !doc.is_object()) return "not a JSON object";
  try {
    CastingRecipe r;
    if (doc.contains("resin") && doc.at("resin").is_object())
      r.resin_name = doc.at("resin").value("name", std::string());
    else if (!doc.contains("dispense"))
      throw std::string("resin: missing (or give dispense)");
    read_dispense(doc, r);
    r.pot_life_s = positive(doc, "pot_life_s", "");
    r.demold_s = positive(doc, "demold_s", "");
    if (!doc.contains("tilt") || !doc.at("tilt").is_object()) throw std::string("tilt: missing");
    const nlohmann::json& t = doc.at("tilt");
    r.tilt.amplitude_deg = positive(t, "amplitude_deg", "tilt.");
    r.tilt.period_s = positive(t, "period_s", "tilt.");
    r.tilt.duration_s = positive(t, "duration_s", "tilt.");
    r.tilt.start_s = t.value("start_s", 0.0);
    if (!(r.tilt.start_s >= 0)) throw std::string("tilt.start_s: must be 0 or more");
    recipe = r;
  } catch (const std::string& key) {
    return key;
  } catch (const nlohmann::json::exception& e) {
    return std::string("bad value: ") + e.what();
  }
  return "";
}

std::string hash_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return "";
  std::uint64_t hash = 0xcbf29ce484222325ULL;
  char buffer[65536];
  while (in.read(buffer, sizeof buffer) || in.gcount() > 0) {
    for (std::streamsize i = 0; i < in.gcount(); ++i) {
      hash ^= static_cast<unsigned char>(buffer[i]);
      hash *= 0x100000001b3ULL;
    }
  }
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(hash));
  return text;
}

JobLoad load_job(const std::string& dir) {
  JobLoad result;
  const std::filesystem::path folder(dir);
  const std::string recipe_path = (folder / "recipe.json").string();
  std::ifstream in(recipe_path);
  if (!in) return {{}, recipe_path + ": cannot read (is this a job folder from `flexmold plan`?)"};
  std::stringstream text;
  text << in.rdbuf();
  if (const std::string e = parse_recipe(text.str(), result.job.recipe); !e.empty())
    return {{}, recipe_path + ": " + e};
  result.job.dir = std::filesystem::absolute(folder).lexically_normal().string();
  result.job.support_gcode = (folder / "support.gcode").string();
  const drivers::GcodeLoadResult gcode = drivers::load_gcode_file(result.job.support_gcode);
  if (!gcode.error.empty()) return {{}, gcode.error};
  if (gcode.job.commands.empty()) return {{}, result.job.support_gcode + ": no commands"};
  result.job.support_hash = hash_file(result.job.support_gcode);
  result.job.support_print_s = gcode.job.estimated_time_s.value_or(0);
  return result;
}

}  // namespace flexcast::cell
