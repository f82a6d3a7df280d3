#include "planner/recipe/recipe_command.h"

#include <cstdio>

#include "planner/cli/arguments.h"
#include "planner/errors.h"
#include "planner/recipe/casting_recipe.h"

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
  ResinLibrary library = read_resin_library(bundled_resin_library_path());
  if (!args.get("--resins", "").empty())
    library = read_resin_library(args.get("--resins", ""), library);
  if (args.has("--list-resins")) {
    for (const Resin& r : library.resins)
      std::printf("%s (%s, %s): pot life %.0f s, demold %.0f s; %s\n", r.name.c_str(),
                  r.maker.c_str(), r.kind.c_str(), r.pot_life_s, r.demold_s, r.source.c_str());
    return kExitOk;
  }
  if (args.positionals().size() != 1 || args.get("-o", "").empty())
    throw UsageError(
        "usage: flexmold recipe flexmold.json|flexmold.stl -o recipe.json [--resin NAME] [--resins "
        "FILE] "
        "[--waste 0.1] [--pour-rate-ml-s 5] [--tilt-period-s 4] [--tilt-amplitude-deg A] "
        "[--list-resins]");
  std::filesystem::path summary = args.positionals().front();
  if (summary.extension() != ".json") summary = mold_summary_path(summary);
  RecipeOptions options;
  options.resin = args.get("--resin", options.resin);
  options.waste_fraction = args.number("--waste", options.waste_fraction);
  options.pour_rate_ml_per_s = args.number("--pour-rate-ml-s", options.pour_rate_ml_per_s);
  options.tilt_period_s = args.number("--tilt-period-s", options.tilt_period_s);
  options.tilt_amplitude_deg = args.number("--tilt-amplitude-deg", options.tilt_amplitude_deg);
  const CastingRecipe r = plan_recipe(read_mold_summary(summary), library, options);
  write_recipe_json(r, args.get("-o", ""));
  std::printf(
      "%s: pour %.1f ml = (cavity %.1f + pour channel %.1f + vents %.1f) ml + %.0f %% waste\n",
      r.resin.name.c_str(), r.pour_volume_ml, r.cavity_volume_ml, r.pour_channel_volume_ml,
      r.vent_volume_ml, 100 * r.waste_fraction);
  std::printf("  part %s %.1f ml = %.1f g, part %s %.1f ml = %.1f g\n", r.resin.part_a.c_str(),
              r.part_a_ml, r.part_a_g, r.resin.part_b.c_str(), r.part_b_ml, r.part_b_g);
  std::printf(
      "  tilt ±%.1f° every %.1f s from %.0f s for %.0f s (pot life %.0f s), demold after %.0f s\n",
      r.tilt.amplitude_deg, r.tilt.period_s, r.tilt.start_s, r.tilt.duration_s, r.resin.pot_life_s,
      r.resin.demold_s);
  if (r.dispense.possible)
    std::printf(
        "  meter-mix pump: one shot of %.1f ml (no cup waste, pour channel overfilled), %g:%g at "
        "%.1f ml/s\n",
        r.dispense.shot_volume_ml, r.dispense.ratio_a, r.dispense.ratio_b, r.dispense.flow_ml_s);
  else
    std::printf(
        "  meter-mix pump: not possible, the maker of %s gives no ratio by volume (weigh it)\n",
        r.resin.name.c_str());
  std::printf("wrote %s\n", args.get("-o", "").c_str());
  return kExitOk;
}

}  // namespace flexcast::cli
