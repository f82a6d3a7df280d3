#include "planner/recipe/casting_recipe.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "planner/errors.h"
#include "tests/helpers/scratch_dir.h"

namespace flexcast {
namespace {

namespace fs = std::filesystem;

MoldSummary summary(double cavity_ml) {
  MoldSummary s;
  s.mold_file = "flexmold.stl";
  s.cavity_volume_ml = cavity_ml;
  s.pour_channel_volume_ml = 2.0;
  s.vent_volume_ml = 1.0;
  s.shaking_angle_deg = 10;
  s.orientation_up = {0, 1, 0};
  MoldOpening pour, vent;
  pour.pour = true;
  pour.cavity_point_mm = {1, 2, 30};
  vent.cavity_point_mm = {-5, 0, 20};
  s.openings = {pour, vent};
  return s;
}

const ResinLibrary& bundled() {
  static const ResinLibrary library = read_resin_library(bundled_resin_library_path());
  return library;
}

TEST(RecipeResinLibrary, ShipsSmoothCast300AndGypsumWithTheirDataSheets) {
  const Resin& sc = bundled().find("smooth-cast 300");
  EXPECT_EQ(sc.ratio_volume_a, 1);
  EXPECT_EQ(sc.ratio_volume_b, 1);
  EXPECT_EQ(sc.ratio_weight_a, 100);
  EXPECT_EQ(sc.ratio_weight_b, 90);
  EXPECT_NEAR(sc.density_a_g_per_ml / sc.density_b_g_per_ml, 100.0 / 90.0, 1e-12);
  EXPECT_NEAR(0.5 * (sc.density_a_g_per_ml + sc.density_b_g_per_ml), sc.mixed_density_g_per_ml,
              1e-12);
  EXPECT_NE(sc.source.find("technical bulletin"), std::string::npos);
  const Resin& gypsum = bundled().find("USG Hydro-Stone gypsum cement");
  EXPECT_EQ(gypsum.kind, "gypsum");
  EXPECT_NE(gypsum.source.find("IG1379"), std::string::npos);
  EXPECT_GT(gypsum.density_a_g_per_ml, 2.0) << "solid volume of the powder";
}

TEST(RecipeCasting, PourVolumeIsCavityChannelVentsPlusWasteSplitByVolumeAndWeight) {
  RecipeOptions o;
  o.waste_fraction = 0.10;
  const CastingRecipe r = plan_recipe(summary(100), bundled(), o);
  EXPECT_NEAR(r.pour_volume_ml, 103 * 1.1, 1e-9);
  EXPECT_NEAR(r.part_a_ml, r.part_b_ml, 1e-9) << "1A:1B by volume";
  EXPECT_NEAR(r.part_a_g / r.part_b_g, 100.0 / 90.0, 1e-9) << "100A:90B by weight";
  EXPECT_NEAR(r.part_a_g + r.part_b_g, r.pour_volume_ml * 1.05, 1e-9);
  EXPECT_EQ(r.vents_mm.size(), 1u);
  EXPECT_EQ(r.pour_hole_mm, Eigen::Vector3d(1, 2, 30));
}

TEST(RecipeCasting, TiltProgramFitsInsideThePotLife) {
  for (const char* name : {"Smooth-Cast 300", "Smooth-Cast 305", "USG Hydro-Stone gypsum cement"}) {
    RecipeOptions o;
    o.resin = name;
    const CastingRecipe r = plan_recipe(summary(150), bundled(), o);
    EXPECT_GE(r.tilt.start_s, r.resin.mixing_s + r.pour_s - 1e-9) << name;
    EXPECT_GT(r.tilt.duration_s, 0) << name;
    EXPECT_LE(r.tilt.start_s + r.tilt.duration_s,
              r.resin.pot_life_s * (1 - o.pot_life_margin) + 1e-9)
        << name;
    EXPECT_DOUBLE_EQ(r.tilt.amplitude_deg, 10) << "the shaking angle the vents assume";
  }
  const CastingRecipe gypsum =
      plan_recipe(summary(150), bundled(), {.resin = "USG Hydro-Stone gypsum cement"});
  EXPECT_NEAR(gypsum.part_a_g / gypsum.part_b_g, 100.0 / 32.0, 1e-9);
  EXPECT_NEAR(gypsum.part_a_g + gypsum.part_b_g, gypsum.pour_volume_ml * 1.906, 1e-6);
}

TEST(RecipeCasting, FailsClearlyForAMissingResinOrAPotLifeTooShort) {
  try {
    plan_recipe(summary(100), bundled(), {.resin = "Unobtainium 9000"});
    ADD_FAILURE() << "unknown resin accepted";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown resin 'Unobtainium 9000'"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("Smooth-Cast 300"), std::string::npos) << e.what();
  }
  try {
    plan_recipe(summary(1000), bundled(), {.resin = "Smooth-Cast 300"});
    ADD_FAILURE() << "a litre poured at 5 ml/s in a 3 min pot life";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("pot life"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(plan_recipe(summary(1000), bundled(), {.resin = "Smooth-Cast 305"}));
}

TEST(RecipeCasting, UserLibraryExtendsAndOverridesTheBundledOne) {
  const testing::ScratchDir dir;
  const fs::path file = dir / "resins.json";
  std::ofstream(file) << R"({"resins": [
    {"name": "Smooth-Cast 300", "mix_ratio_by_volume": [1, 1], "mix_ratio_by_weight": [100, 90],
     "mixed_density_g_per_ml": 1.10, "pot_life_s": 200, "demold_s": 700, "source": "lab measurement 2026-12-01"},
    {"name": "My Epoxy", "mix_ratio_by_volume": [2, 1], "mix_ratio_by_weight": [100, 45],
     "mixed_density_g_per_ml": 1.15, "pot_life_s": 2400, "demold_s": 86400, "source": "maker TDS rev 3"}]})";
  const ResinLibrary merged = read_resin_library(file, bundled());
  fs::remove(file);
  EXPECT_DOUBLE_EQ(merged.find("Smooth-Cast 300").mixed_density_g_per_ml, 1.10);
  const CastingRecipe r = plan_recipe(summary(60), merged, {.resin = "My Epoxy"});
  EXPECT_NEAR(r.part_a_ml / r.part_b_ml, 2.0, 1e-9);
  EXPECT_NEAR(r.part_a_g / r.part_b_g, 100.0 / 45.0, 1e-9);
  EXPECT_EQ(merged.resins.size(), bundled().resins.size() + 1);
}

// A meter-mix pump mixes in its nozzle: no cup waste, but the pour channel gets its overfill.
TEST(RecipeCasting, DispenseShotIsTheCastVolumeWithoutCupWastePlusTheChannelOverfill) {
  RecipeOptions o;
  o.waste_fraction = 0.10;
  o.pour_channel_overfill = 0.25;
  const CastingRecipe r = plan_recipe(summary(100), bundled(), o);
  ASSERT_TRUE(r.dispense.possible);
  EXPECT_NEAR(r.dispense.shot_volume_ml, 100 + 1.0 + 2.0 * 1.25, 1e-9);
  EXPECT_LT(r.dispense.shot_volume_ml, r.pour_volume_ml) << "no cup waste";
  EXPECT_EQ(r.dispense.ratio_a, 1);
  EXPECT_EQ(r.dispense.ratio_b, 1);
  EXPECT_DOUBLE_EQ(r.dispense.flow_ml_s, o.pour_rate_ml_per_s);
  const CastingRecipe epoxy_like =
      plan_recipe(summary(100), bundled(), {.resin = "Smooth-Cast 305"});
  EXPECT_EQ(epoxy_like.dispense.ratio_a / epoxy_like.dispense.ratio_b,
            epoxy_like.resin.ratio_volume_a / epoxy_like.resin.ratio_volume_b);
  EXPECT_THROW(plan_recipe(summary(100), bundled(), {.pour_channel_overfill = -0.1}), UsageError);
  const CastingRecipe gypsum =
      plan_recipe(summary(100), bundled(), {.resin = "USG Hydro-Stone gypsum cement"});
  EXPECT_FALSE(gypsum.dispense.possible) << "gypsum has no volume ratio: it is weighed, not pumped";
}

TEST(RecipeCasting, RecipeJsonHasTheDesignKeys) {
  const testing::ScratchDir dir;
  const fs::path file = dir / "recipe.json";
  write_recipe_json(plan_recipe(summary(80), bundled()), file);
  std::ifstream in(file);
  const nlohmann::json j = nlohmann::json::parse(in);
  fs::remove(file);
  for (const char* key :
       {"cavity_volume_ml", "pour_volume_ml", "resin", "part_a_ml", "part_b_ml", "part_a_g",
        "part_b_g", "pot_life_s", "demold_s", "tilt", "orientation_up", "pour_hole_mm", "vents_mm"})
    EXPECT_TRUE(j.contains(key)) << key;
  for (const char* key : {"name", "mix_ratio_by_volume", "mix_ratio_by_weight", "density_g_per_ml"})
    EXPECT_TRUE(j["resin"].contains(key)) << key;
  for (const char* key : {"amplitude_deg", "period_s", "duration_s"})
    EXPECT_TRUE(j["tilt"].contains(key)) << key;
  for (const char* key : {"shot_volume_ml", "ratio_a", "ratio_b", "flow_ml_s"})
    EXPECT_TRUE(j["dispense"].contains(key)) << key;
  EXPECT_NEAR(j["dispense"]["shot_volume_ml"].get<double>(), 80 + 1 + 2 * 1.25, 1e-9);
  EXPECT_EQ(j["vents_mm"].size(), 1u);
}

TEST(RecipeCommand, WritesRecipeAndRejectsAMissingResin) {
  const testing::ScratchDir scratch;
  const fs::path& dir = scratch.path();
  write_mold_summary(summary(50), dir / "flexmold.json");
  const std::string tool = std::string(FLEXCAST_BUILD_DIR) + "/planner/flexmold";
  int status =
      std::system((tool + " recipe " + (dir / "flexmold.stl").string() + " -o " +
                   (dir / "recipe.json").string() + " > " + (dir / "log").string() + " 2>&1")
                      .c_str());
  EXPECT_EQ(WEXITSTATUS(status), 0);
  EXPECT_TRUE(fs::exists(dir / "recipe.json"));
  status = std::system((tool + " recipe " + (dir / "flexmold.json").string() + " --resin Nope -o " +
                        (dir / "r2.json").string() + " > " + (dir / "log").string() + " 2>&1")
                           .c_str());
  EXPECT_EQ(WEXITSTATUS(status), 1);
  std::ifstream log(dir / "log");
  const std::string text((std::istreambuf_iterator<char>(log)), {});
  EXPECT_NE(text.find("unknown resin 'Nope'"), std::string::npos) << text;
  EXPECT_FALSE(fs::exists(dir / "r2.json"));
}

}  // namespace
}  // namespace flexcast
