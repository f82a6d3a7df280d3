#pragma once
// Slicing the support with PrusaSlicer's command line (DESIGN: we do not write a slicer):
// `prusa-slicer --export-gcode --load PROFILE MODEL.stl -o OUT.gcode`, headless (no display is
// needed for --export-gcode), with the profile shipped in data/profiles; the estimated print
// time is read back from the comment PrusaSlicer writes into the G-code.

#include <cstdint>
#include <filesystem>
#include <string>

namespace flexcast {

/// Options of slice_with_prusaslicer.
struct SliceOptions {
  std::filesystem::path profile;            ///< empty: data/profiles/support_pla_marlin.ini
  std::string executable = "prusa-slicer";  ///< the slicer's command
};

/// What slicing produced.
struct SliceResult {
  double estimated_print_s = 0;    ///< PrusaSlicer's estimate (normal mode)
  std::string estimated_text;      ///< as written, e.g. "1h 12m 5s"
  std::size_t gcode_lines = 0;     ///< lines in the G-code
  std::uintmax_t gcode_bytes = 0;  ///< size of the G-code file
  double filament_mm = 0;          ///< filament length PrusaSlicer reports
  double filament_cm3 = 0;         ///< filament volume PrusaSlicer reports
  double filament_g = 0;           ///< filament weight (the profile's filament_density)
  std::string log;                 ///< the slicer's console output
};

/// The profile shipped in the repository.
std::filesystem::path bundled_support_profile_path();

/// Seconds in a PrusaSlicer duration such as "1d 2h 3m 4s" or "45s"; -1 if malformed.
double parse_prusaslicer_duration_s(const std::string& text);

/// The text of PrusaSlicer's "; estimated printing time (normal mode) = 1h 2m 3s" line in
/// `gcode` ("1h 2m 3s"), or "" when the file has none or cannot be read.
std::string print_time_estimate(const std::filesystem::path& gcode);

/// Slices `stl` into `gcode` (written atomically); IoError if the slicer is missing, fails, or
/// writes no time estimate (the message carries the slicer's last output lines).
SliceResult slice_with_prusaslicer(const std::filesystem::path& stl,
                                   const std::filesystem::path& gcode,
                                   const SliceOptions& options = {});

}  // namespace flexcast
