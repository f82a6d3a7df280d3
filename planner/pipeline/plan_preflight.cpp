#include "planner/pipeline/plan_preflight.h"

#include <cstdio>
#include <system_error>

#include "planner/errors.h"
#include "planner/recipe/resin_library.h"
#include "planner/text_format.h"
#include "planner/units.h"

namespace flexcast {
namespace {

std::string millimetres(double v) {
  return format_number(v, 3) + " mm";
}

}  // namespace

void prepare_job_folder(const std::filesystem::path& dir, bool force) {
  std::error_code ec;
  const auto status = std::filesystem::status(dir, ec);
  if (std::filesystem::exists(status)) {
    if (!std::filesystem::is_directory(status))
      throw IoError(dir.string() +
                    ": -o names a file, not a folder; give the job folder to create");
    const bool empty = std::filesystem::is_empty(dir, ec);
    if (!ec && !empty && !std::filesystem::exists(dir / ".stamps") && !force)
      throw UsageError(dir.string() +
                       ": the folder is not empty and is not a job folder of flexmold plan (no " +
                       ".stamps); plan would overwrite its files. Choose an empty or new folder, "
                       "or pass --force");
  }
  std::filesystem::create_directories(dir, ec);
  if (ec) throw IoError(dir.string() + ": cannot create the job folder: " + ec.message());
}

void check_default_unit_size(double largest, const std::string& mesh, const std::string& command) {
  const double as_metres_mm = largest * mm_per_unit(LengthUnit::kMetre);
  if (as_metres_mm >= kUsualSizeMinMm / kUnitGuessMargin &&
      as_metres_mm <= kUsualSizeMaxMm * kUnitGuessMargin)
    return;
  std::string advice;
  for (LengthUnit unit : {LengthUnit::kCentimetre, LengthUnit::kMillimetre}) {
    const double mm = largest * mm_per_unit(unit);
    if (mm >= kUsualSizeMinMm / kUnitGuessMargin && mm <= kUsualSizeMaxMm * kUnitGuessMargin) {
      advice = "; in " + std::string(unit_name(unit)) + " it is " + millimetres(mm) + ": run\n  " +
               command + " --units " + std::string(unit_name(unit));
      break;
    }
  }
  if (advice.empty())
    advice = "; no unit puts it in range: give the size you want, e.g. run\n  " + command +
             " --size-mm 120";
  throw InvalidMesh(mesh + ": read in metres (the default), its largest dimension is " +
                    millimetres(as_metres_mm) + ", far outside the usual " +
                    millimetres(kUsualSizeMinMm) + " to " + millimetres(kUsualSizeMaxMm) + advice +
                    "\n(or pass --units m to plan it at this size)");
}

void validate_plan_options(const PlanOptions& o) {
  if (o.mesh_error_mm > kMaxMeshErrorMm)
    throw UsageError("--mesh-error-mm must be at most " + format_number(kMaxMeshErrorMm, 3) +
                     " mm (MoldGen's limit), got " + format_number(o.mesh_error_mm, 6));
  if (!o.resin.empty()) read_resin_library(bundled_resin_library_path()).find(o.resin);
}

}  // namespace flexcast
