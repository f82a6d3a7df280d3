#pragma once
// Length units of input meshes. The seed's convention is 1 unit = 1 m; scans arrive in any unit,
// so `--units auto` infers metres, centimetres or millimetres from the size, and `--size-mm L`
// scales the largest dimension to L millimetres.

#include <string>
#include <string_view>

#include "planner/mesh/indexed_mesh.h"

namespace flexcast {

/// Units a mesh file's coordinates may be in.
enum class LengthUnit { kAuto, kMetre, kCentimetre, kMillimetre };

/// Parses "auto", "m", "cm" or "mm"; UsageError otherwise.
LengthUnit parse_length_unit(std::string_view text);

/// "m", "cm", "mm" ("auto" for kAuto).
std::string_view unit_name(LengthUnit unit);

/// Millimetres per unit (1000 for metres); kAuto is not allowed.
double mm_per_unit(LengthUnit unit);

/// The unit under which the largest dimension lands closest (on a log scale) to the castable
/// range 50–180 mm; a 0.12-unit mesh reads as metres, 12 as centimetres, 120 as millimetres.
LengthUnit infer_length_unit(double largest_dimension);

/// How a mesh was brought to millimetres, for the report.
struct UnitConversion {
  LengthUnit unit = LengthUnit::kMetre;  ///< unit the file was read in (after inference)
  bool inferred = false;                 ///< true when --units auto chose it
  double scale_to_mm = 1000.0;           ///< factor applied to the file's coordinates
  std::string note;                      ///< one sentence for the console, e.g. what was inferred
};

/// Scales `mesh` in place to millimetres; `size_mm` > 0 then rescales so the largest dimension
/// is `size_mm`. `declared` is a unit the file itself names (3MF), used by kAuto when present.
UnitConversion convert_to_mm_in_place(IndexedMesh& mesh, LengthUnit unit, double size_mm,
                                      std::string_view declared = {});

}  // namespace flexcast
