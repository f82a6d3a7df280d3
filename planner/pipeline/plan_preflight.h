#pragma once
// What `flexmold plan` checks before its first stage, so that a mistake costs seconds, not the
// minutes of the stages before the one that would have failed: the output folder, the size the
// default unit gives the mesh, and every option's value.

#include <filesystem>
#include <string>

#include "planner/pipeline/plan.h"

namespace flexcast {

/// The largest dimension a castable artefact usually has, mm (the planner's tested range).
constexpr double kUsualSizeMinMm = 50.0;
/// Upper end of that range, mm.
constexpr double kUsualSizeMaxMm = 180.0;
/// How far outside the range a size must be before plan refuses to guess (factor).
constexpr double kUnitGuessMargin = 3.0;

/// Prepares the job folder `dir` (absolute): refuses a file, and a non-empty folder that holds no
/// `.stamps` of an earlier plan unless `force`; creates it. IoError/UsageError naming the path.
void prepare_job_folder(const std::filesystem::path& dir, bool force);

/// Refuses (InvalidMesh, exit 2) a mesh whose largest dimension, read in the default unit
/// (metres), is more than kUnitGuessMargin outside the usual range, naming the `--units` that
/// puts it in range and the command to run. `command` is the plan command line as typed.
void check_default_unit_size(double largest_dimension_in_file_units, const std::string& mesh,
                             const std::string& command);

/// The largest `--mesh-error-mm` MoldGen takes, mm.
constexpr double kMaxMeshErrorMm = 0.5;

/// Checks what the command line's own checks cannot (the lean mesh bound's upper limit, the
/// resin's name in the bundled library) before the first stage runs; UsageError naming the option.
void validate_plan_options(const PlanOptions& options);

}  // namespace flexcast
