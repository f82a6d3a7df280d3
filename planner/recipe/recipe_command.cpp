#include "planner/recipe/recipe_command.h"

#include <cstdio>

#include "planner/cli/arguments.h"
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

int run_recipe_command(int argc, char** argv, int first) {
  Arguments args;
  args.option("-o")
      .option("--resin")
      .option("--resins")
      .option("--waste")
      .option("--pour-rate-ml-s");
  args.option("--tilt-period-s").option("--tilt-amplitude-deg").flag("--list-resins");
  args.parse(argc, argv, first);
  if (args.has("--list-resins")) {
    for (const Resin& r : recipe_resin_library(args.get("--resins", "")).resins)
      std::printf("%s (%s, %s): pot life %.0f s, demold %.0f s; %s\n", r.name.c_str(),
                  r.maker.c_str(), r.kind.c_str(), r.pot_life_s, r.demold_s, r.source.c_str());
    return kExitOk;
  }
  if (args.positionals().size() != 1 || args.get("-o", "").empty())
    throw UsageError(
        "usage: flexmold recipe flexmold.json|flexmold.stl -o recipe.json [--resin NAME] [--resins "
        "FILE] [--waste 0.1] [--pour-rate-ml-s 5] [--tilt-period-s 4] [--tilt-amplitude-deg A] "
        "[--list-resins]");
  RecipeStageOptions o;
  o.summary = args.positionals().front();
  o.output = args.get("-o", "");
  o.resins = args.get("--resins", "");
  o.recipe.resin = args.get("--resin", o.recipe.resin);
  o.recipe.waste_fraction = args.number("--waste", o.recipe.waste_fraction);
  o.recipe.pour_rate_ml_per_s = args.number("--pour-rate-ml-s", o.recipe.pour_rate_ml_per_s);
  o.recipe.tilt_period_s = args.number("--tilt-period-s", o.recipe.tilt_period_s);
  o.recipe.tilt_amplitude_deg = args.number("--tilt-amplitude-deg", o.recipe.tilt_amplitude_deg);
  o.report = stdout;
  run_recipe_stage(o);
  return kExitOk;
}

}  // namespace flexcast::cli
