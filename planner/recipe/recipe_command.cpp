#include "planner/recipe/recipe_command.h"

#include <cstdio>

#include "planner/cli/command_line.h"
#include "planner/cli/report_stream.h"
#include "planner/errors.h"

namespace flexcast {
namespace {

// The recipe for people.
void print_recipe(std::FILE* out, const CastingRecipe& r) {
  say(out, "%s: pour %.1f ml = (cavity %.1f + pour channel %.1f + vents %.1f) ml + %.0f %% waste\n",
      r.resin.name.c_str(), r.pour_volume_ml, r.cavity_volume_ml, r.pour_channel_volume_ml,
      r.vent_volume_ml, 100 * r.waste_fraction);
  say(out, "  part %s %.1f ml = %.1f g, part %s %.1f ml = %.1f g\n", r.resin.part_a.c_str(),
      r.part_a_ml, r.part_a_g, r.resin.part_b.c_str(), r.part_b_ml, r.part_b_g);
  say(out,
      "  tilt ±%.1f° every %.1f s from %.0f s for %.0f s (pot life %.0f s), demold after %.0f s\n",
      r.tilt.amplitude_deg, r.tilt.period_s, r.tilt.start_s, r.tilt.duration_s, r.resin.pot_life_s,
      r.resin.demold_s);
  if (r.dispense.possible)
    say(out,
        "  meter-mix pump: one shot of %.1f ml (no cup waste, pour channel overfilled), %g:%g at "
        "%.1f ml/s\n",
        r.dispense.shot_volume_ml, r.dispense.ratio_a, r.dispense.ratio_b, r.dispense.flow_ml_s);
  else
    say(out,
        "  meter-mix pump: not possible, the maker of %s gives no ratio by volume (weigh it)\n",
        r.resin.name.c_str());
}

}  // namespace

ResinLibrary recipe_resin_library(const std::filesystem::path& resins) {
  ResinLibrary library = read_resin_library(bundled_resin_library_path());
  if (!resins.empty()) library = read_resin_library(resins, library);
  return library;
}

CastingRecipe run_recipe_stage(const RecipeStageOptions& o) {
  std::filesystem::path summary = o.summary;
  if (summary.extension() != ".json") summary = mold_summary_path(summary);
  const ResinLibrary library = recipe_resin_library(o.resins);
  const CastingRecipe r = plan_recipe(read_mold_summary(summary), library, o.recipe);
  write_recipe_json(r, o.output);
  print_recipe(o.report, r);
  say(o.report, "wrote %s\n", o.output.string().c_str());
  return r;
}

}  // namespace flexcast

namespace flexcast::cli {
namespace {

void add_recipe_flags(CLI::App& app, RecipeStageOptions& o, bool& list_resins) {
  RecipeOptions& r = o.recipe;
  app.add_option("SUMMARY", o.summary, "MoldGen's flexmold.json (or the flexmold.stl beside it)")
      ->type_name("");
  app.add_option("-o", o.output, "the recipe to write")->type_name("recipe.json");
  app.add_option("--resin", r.resin, "the casting resin, by its name in the library")
      ->type_name("NAME")
      ->capture_default_str();
  app.add_option("--resins", o.resins, "a resin library of your own, read over the bundled one")
      ->type_name("FILE");
  add_number(app, "--waste", r.waste_fraction, "F",
             "extra share mixed for what stays in the cup and on the stick");
  add_number(app, "--pour-rate-ml-s", r.pour_rate_ml_per_s, "ML/S", "steady pour rate");
  add_number(app, "--tilt-period-s", r.tilt_period_s, "S", "one full rock, one side and back");
  add_number(app, "--tilt-amplitude-deg", r.tilt_amplitude_deg, "DEG",
             "tilt each side (0: the shaking angle the vents were planned for)");
  app.add_flag("--list-resins", list_resins, "list the resins of the library and stop");
}

}  // namespace

int run_recipe_command(int argc, char** argv, int first) {
  const auto app = command_app("recipe", "The casting recipe: resin volumes, pot life, tilt.");
  RecipeStageOptions o;
  bool list_resins = false;
  add_recipe_flags(*app, o, list_resins);
  parse_command_line(*app, argc, argv, first);
  if (list_resins) {
    for (const Resin& r : recipe_resin_library(o.resins).resins)
      std::printf("%s (%s, %s): pot life %.0f s, demold %.0f s; %s\n", r.name.c_str(),
                  r.maker.c_str(), r.kind.c_str(), r.pot_life_s, r.demold_s, r.source.c_str());
    return kExitOk;
  }
  if (o.summary.empty() || o.output.empty())
    throw UsageError("SUMMARY and -o are required (or --list-resins)\n" + usage_line(*app));
  o.report = stdout;
  run_recipe_stage(o);
  return kExitOk;
}

}  // namespace flexcast::cli
