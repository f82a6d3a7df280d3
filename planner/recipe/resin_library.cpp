#include "planner/recipe/resin_library.h"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>

#include "planner/errors.h"

namespace flexcast {
namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

Resin parse_resin(const nlohmann::json& j, const std::string& where) {
  Resin r;
  std::string key;
  auto need = [&](const char* k) -> const nlohmann::json& {
    key = k;
    if (!j.contains(k)) throw UsageError(where + ": missing key '" + k + "'");
    return j.at(k);
  };
  try {
    r.name = need("name").get<std::string>();
    const std::string at = where + ", resin '" + r.name + "'";
    r.maker = j.value("maker", "");
    r.kind = j.value("kind", "");
    r.part_a = j.value("part_a", "A");
    r.part_b = j.value("part_b", "B");
    const auto weight = need("mix_ratio_by_weight").get<std::vector<double>>();
    if (weight.size() != 2 || !(weight[0] > 0) || !(weight[1] > 0))
      throw UsageError(at + ": mix_ratio_by_weight must be two positive numbers [A, B]");
    r.ratio_weight_a = weight[0];
    r.ratio_weight_b = weight[1];
    r.mixed_density_g_per_ml = need("mixed_density_g_per_ml").get<double>();
    r.pot_life_s = need("pot_life_s").get<double>();
    r.demold_s = need("demold_s").get<double>();
    r.mixing_s = j.value("mixing_s", 60.0);
    r.source = need("source").get<std::string>();
    if (!(r.mixed_density_g_per_ml > 0) || !(r.pot_life_s > 0) || !(r.demold_s > 0) ||
        r.mixing_s < 0)
      throw UsageError(at + ": density, pot life and demold time must be positive");
    if (r.source.empty())
      throw UsageError(at + ": 'source' must name the data sheet the numbers come from");
    const double fa = r.ratio_weight_a / (r.ratio_weight_a + r.ratio_weight_b), fb = 1 - fa;
    if (j.contains("mix_ratio_by_volume")) {
      key = "mix_ratio_by_volume";
      const auto volume = j.at("mix_ratio_by_volume").get<std::vector<double>>();
      if (volume.size() != 2 || !(volume[0] > 0) || !(volume[1] > 0))
        throw UsageError(at + ": mix_ratio_by_volume must be two positive numbers [A, B]");
      r.ratio_volume_a = volume[0];
      r.ratio_volume_b = volume[1];
      r.metered_by_volume = true;
      const double va = volume[0] / (volume[0] + volume[1]);
      r.density_a_g_per_ml = r.mixed_density_g_per_ml * fa / va;
      r.density_b_g_per_ml = r.mixed_density_g_per_ml * fb / (1 - va);
    } else {
      r.density_b_g_per_ml = need("part_b_density_g_per_ml").get<double>();
      const double volume_a_per_g = 1.0 / r.mixed_density_g_per_ml - fb / r.density_b_g_per_ml;
      if (!(r.density_b_g_per_ml > 0) || !(volume_a_per_g > 0))
        throw UsageError(at + ": mixed density " + std::to_string(r.mixed_density_g_per_ml) +
                         " g/ml is not reachable with part B at " +
                         std::to_string(r.density_b_g_per_ml) + " g/ml");
      r.density_a_g_per_ml = fa / volume_a_per_g;
      r.ratio_volume_a = fa / r.density_a_g_per_ml;
      r.ratio_volume_b = fb / r.density_b_g_per_ml;
    }
  } catch (const nlohmann::json::exception& e) {
    throw UsageError(where + ", resin '" + r.name + "': key '" + key +
                     "' has the wrong type: " + e.what());
  }
  return r;
}

}  // namespace

const Resin& ResinLibrary::find(const std::string& name) const {
  for (const Resin& r : resins)
    if (lower(r.name) == lower(name)) return r;
  std::string known;
  for (const Resin& r : resins) known += (known.empty() ? "'" : ", '") + r.name + "'";
  throw UsageError("unknown resin '" + name + "'; the library has " + known +
                   " (add yours to a file passed with --resins)");
}

std::filesystem::path bundled_resin_library_path() {
  return std::filesystem::path(FLEXCAST_DATA_DIR) / "resins" / "resins.json";
}

ResinLibrary read_resin_library(const std::filesystem::path& path, ResinLibrary base) {
  std::ifstream in(path);
  if (!in)
    throw IoError("cannot open resin library " + path.string() + ": " + std::strerror(errno));
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw UsageError(path.string() + ": not JSON: " + e.what());
  }
  if (!doc.contains("resins") || !doc.at("resins").is_array())
    throw UsageError(path.string() + ": missing array 'resins'");
  std::size_t index = 0;
  for (const nlohmann::json& j : doc.at("resins")) {
    Resin r = parse_resin(j, path.string() + " resins[" + std::to_string(index++) + "]");
    auto same = std::find_if(base.resins.begin(), base.resins.end(),
                             [&](const Resin& o) { return lower(o.name) == lower(r.name); });
    if (same != base.resins.end())
      *same = std::move(r);
    else
      base.resins.push_back(std::move(r));
  }
  return base;
}

}  // namespace flexcast
