#include "planner/units.h"

#include <cmath>
#include <cstdio>

#include "planner/errors.h"

namespace flexcast {

LengthUnit parse_length_unit(std::string_view text) {
  if (text == "auto") return LengthUnit::kAuto;
  if (text == "m") return LengthUnit::kMetre;
  if (text == "cm") return LengthUnit::kCentimetre;
  if (text == "mm") return LengthUnit::kMillimetre;
  throw UsageError("--units: unknown unit '" + std::string(text) + "'; expected auto, m, cm or mm");
}

std::string_view unit_name(LengthUnit unit) {
  switch (unit) {
    case LengthUnit::kAuto:
      return "auto";
    case LengthUnit::kMetre:
      return "m";
    case LengthUnit::kCentimetre:
      return "cm";
    case LengthUnit::kMillimetre:
      return "mm";
  }
  return "?";
}

double mm_per_unit(LengthUnit unit) {
  switch (unit) {
    case LengthUnit::kMetre:
      return 1000.0;
    case LengthUnit::kCentimetre:
      return 10.0;
    case LengthUnit::kMillimetre:
      return 1.0;
    case LengthUnit::kAuto:
      break;
  }
  throw UsageError("mm_per_unit: the unit must be resolved before conversion");
}

LengthUnit infer_length_unit(double largest_dimension) {
  const double target_mm = std::sqrt(50.0 * 180.0);  // middle of the castable range, log scale
  LengthUnit best = LengthUnit::kMetre;
  double best_distance = INFINITY;
  for (LengthUnit u : {LengthUnit::kMetre, LengthUnit::kCentimetre, LengthUnit::kMillimetre}) {
    const double distance = std::fabs(std::log(largest_dimension * mm_per_unit(u) / target_mm));
    if (distance < best_distance) {
      best_distance = distance;
      best = u;
    }
  }
  return best;
}

UnitConversion convert_to_mm_in_place(IndexedMesh& mesh, LengthUnit unit, double size_mm,
                                      std::string_view declared) {
  UnitConversion conversion;
  const double largest = bounding_box(mesh).size().maxCoeff();
  char buf[200];
  if (unit == LengthUnit::kAuto) {
    conversion.inferred = true;
    if (declared == "mm" || declared == "cm" || declared == "m") {
      unit = parse_length_unit(declared);
      std::snprintf(buf, sizeof buf, "units: the file declares %s", std::string(declared).c_str());
    } else {
      unit = infer_length_unit(largest);
      std::snprintf(buf, sizeof buf,
                    "units: inferred %s from the largest dimension %.4g (%.4g mm as %s)",
                    std::string(unit_name(unit)).c_str(), largest, largest * mm_per_unit(unit),
                    std::string(unit_name(unit)).c_str());
    }
    conversion.note = buf;
  }
  conversion.unit = unit;
  conversion.scale_to_mm = mm_per_unit(unit);
  if (size_mm > 0) {
    if (!(largest > 0))
      throw InvalidMesh("--size-mm: the mesh has zero extent and cannot be scaled");
    conversion.scale_to_mm = size_mm / largest;
    std::snprintf(buf, sizeof buf, "size: scaled by %.6g so the largest dimension is %.4g mm",
                  conversion.scale_to_mm, size_mm);
    conversion.note += (conversion.note.empty() ? "" : "; ") + std::string(buf);
  }
  scale_in_place(mesh, conversion.scale_to_mm);
  return conversion;
}

}  // namespace flexcast
