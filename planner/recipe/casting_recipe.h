#pragma once
// The casting recipe (seed 3.6–3.7): how much to mix of which parts, and the tilt program that
// releases bubbles while the resin can still flow. Pour volume = cavity + pour channel + vents,
// plus a stated waste allowance; the tilt program starts after mixing and pouring and ends,
// with a margin, before the pot life runs out.

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "planner/moldgen/mold_summary.h"
#include "planner/recipe/resin_library.h"

namespace flexcast {

/// Options of plan_recipe.
struct RecipeOptions {
  std::string resin = "Smooth-Cast 300";  ///< name in the resin library
  double waste_fraction = 0.10;           ///< extra mixed for what stays in cup and on stick
  double pour_rate_ml_per_s = 5.0;        ///< steady pour through the funnel
  double tilt_amplitude_deg = 0;          ///< 0: the shaking angle the vents were planned for
  double tilt_period_s = 4.0;             ///< one full rock, one side and back
  double pot_life_margin = 0.2;           ///< share of the pot life left unused at the end
  double pour_channel_overfill = 0.25;    ///< extra share of the pour channel dosed by a pump, so
                                          ///< the channel stays full while the cast settles
};

/// One shot of a meter-mix dispenser: mixed in the nozzle, so no cup waste.
struct DispenseShot {
  bool possible = false;      ///< false when the maker gives no volume ratio (gypsum: weighed)
  double shot_volume_ml = 0;  ///< cavity + pour channel + vents + the pour channel's overfill
  double ratio_a = 0;         ///< parts of A by volume
  double ratio_b = 0;         ///< parts of B by volume
  double flow_ml_s = 0;       ///< A+B flow rate: the pour rate the funnel takes
};

/// Tilt program for bubble release.
struct TiltProgram {
  double amplitude_deg = 0;  ///< tilt either side of the casting orientation
  double period_s = 0;       ///< full rock
  double start_s = 0;        ///< from the start of mixing (after mixing and pouring)
  double duration_s = 0;     ///< whole periods that end before the pot-life margin
};

/// Everything recipe.json holds.
struct CastingRecipe {
  Resin resin;                              ///< the material
  double cavity_volume_ml = 0;              ///< the cast object
  double pour_channel_volume_ml = 0;        ///< pour hole and funnel seat
  double vent_volume_ml = 0;                ///< vents and straws
  double waste_fraction = 0;                ///< allowance used
  double pour_volume_ml = 0;                ///< to mix: (cavity + channel + vents) (1 + waste)
  double part_a_ml = 0, part_b_ml = 0;      ///< parts by volume
  double part_a_g = 0, part_b_g = 0;        ///< parts by weight
  double pour_s = 0;                        ///< pouring time at the pour rate
  TiltProgram tilt;                         ///< bubble release
  DispenseShot dispense;                    ///< the same cast dosed by a meter-mix pump
  Eigen::Vector3d orientation_up{0, 0, 1};  ///< casting up in the input mesh's frame
  Eigen::Vector3d pour_hole_mm{0, 0, 0};    ///< pour hole, mold frame
  std::vector<Eigen::Vector3d> vents_mm;    ///< vents, mold frame
};

/// The recipe for a mold; UsageError if the resin is unknown or its pot life leaves no time to
/// pour and tilt.
CastingRecipe plan_recipe(const MoldSummary& mold, const ResinLibrary& library,
                          const RecipeOptions& options = {});

/// Writes recipe.json (keys in DESIGN.md) atomically; IoError on failure.
void write_recipe_json(const CastingRecipe& recipe, const std::filesystem::path& path);

}  // namespace flexcast
