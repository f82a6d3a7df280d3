#pragma once
// A job folder as the cell reads it (the folder `flexmold plan` writes): the casting recipe
// (recipe.json, with its `dispense` block for the meter-mix pump) and the support G-code with
// its content hash (the key of the journal's support inventory).

#include <string>

namespace flexcast::cell {

/// The tilt program of the recipe.
struct TiltProgram {
  double amplitude_deg = 5;  ///< swing either side, °
  double period_s = 2;       ///< one full cycle, s
  double start_s = 0;        ///< after the first pour of a tray, s
  double duration_s = 60;    ///< total rocking time, s
};

/// What the cell needs from recipe.json.
struct CastingRecipe {
  double shot_volume_ml = 0;  ///< A+B per mold, mL (dispense.shot_volume_ml)
  double ratio_a = 1;         ///< parts of A by volume
  double ratio_b = 1;         ///< parts of B by volume
  double flow_ml_s = 10;      ///< A+B flow rate, mL/s
  double pot_life_s = 600;    ///< working time of mixed resin, s
  double demold_s = 1800;     ///< cure time before demolding, s
  TiltProgram tilt;           ///< rocking after the pour
  std::string resin_name;     ///< for people
  /// Component A of one shot, mL.
  double shot_a_ml() const { return shot_volume_ml * ratio_a / (ratio_a + ratio_b); }
  /// Component B of one shot, mL.
  double shot_b_ml() const { return shot_volume_ml * ratio_b / (ratio_a + ratio_b); }
};

/// A job folder.
struct Job {
  std::string dir;             ///< the folder
  CastingRecipe recipe;        ///< from recipe.json
  std::string support_gcode;   ///< path of support.gcode
  std::string support_hash;    ///< FNV-1a 64 of support.gcode, hex
  double support_print_s = 0;  ///< the slicer's print-time estimate (0 when absent), s
};

/// Outcome of load_job().
struct JobLoad {
  Job job;            ///< valid when error is empty
  std::string error;  ///< what is missing or wrong, naming the file and key
};

/// Reads recipe.json and hashes support.gcode in `dir`.
JobLoad load_job(const std::string& dir);
/// Parses a recipe document; "" or the key that is wrong.
std::string parse_recipe(const std::string& json_text, CastingRecipe& recipe);
/// FNV-1a 64 of a file's bytes as 16 hex digits ("" when unreadable).
std::string hash_file(const std::string& path);

}  // namespace flexcast::cell
