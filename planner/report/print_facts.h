#pragma once
// What a print shop and a printer ask about a job's files (issue 18): the mold's file size,
// triangle count and TPU volume, and the support's print time, filament (length, volume,
// weight) and G-code size, read from the files themselves (flexmold.stl, flexmold.3mf,
// support.gcode) so the report shows what will be uploaded. Rows for report.html's tables.

#include <cstdint>
#include <filesystem>
#include <string>

namespace flexcast {

/// The mold's files.
struct MoldFileFacts {
  bool present = false;              ///< flexmold.stl was found and read
  std::uintmax_t stl_bytes = 0;      ///< size of the STL
  std::uintmax_t threemf_bytes = 0;  ///< size of flexmold.3mf beside it (0: none)
  std::size_t triangles = 0;         ///< triangles in the STL
  double tpu_volume_ml = 0;          ///< enclosed volume of the mold (the TPU to print)
  std::string note;                  ///< why it is not present
};

/// The support's G-code, as PrusaSlicer wrote it.
struct GcodeFacts {
  bool present = false;         ///< the G-code was found and carries an estimate
  std::uintmax_t bytes = 0;     ///< size of the G-code
  std::string print_time_text;  ///< "2h 3m 4s" as PrusaSlicer wrote it
  double filament_mm = 0;       ///< filament length
  double filament_cm3 = 0;      ///< filament volume
  double filament_g = 0;        ///< filament weight (PrusaSlicer's, or volume × density)
  std::string note;             ///< why it is not present
};

/// PLA's density, g/cm³: weight of the filament when the profile sets no density.
constexpr double kPlaDensity_g_cm3 = 1.24;

/// Reads `stl` (binary or ASCII) and `stl` with extension .3mf; never throws (see `note`).
MoldFileFacts read_mold_file_facts(const std::filesystem::path& stl);

/// Reads PrusaSlicer's closing comments in `gcode`; the weight is volume × `density_g_cm3` when
/// the G-code's own weight is 0 (a profile without filament density). Never throws.
GcodeFacts read_gcode_facts(const std::filesystem::path& gcode,
                            double density_g_cm3 = kPlaDensity_g_cm3);

/// Table rows (<tr><th>…</th><td>…</td></tr>) for the mold section.
std::string mold_file_rows_html(const MoldFileFacts& facts);

/// Table rows for the support section.
std::string gcode_rows_html(const GcodeFacts& facts);

}  // namespace flexcast
