#pragma once
// `flexmold repair MESH -o FIXED [--units U] [--size-mm L] [--voxel-mm V] [--max-deviation-mm D]
// [--keep-components] [--json] [--report FILE]`: exit 0 repaired (FIXED written, in mm), 1 usage
// or I/O error, 2 the mesh cannot be repaired (FIXED not written; the reason on stderr).

#include <cstdio>
#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <string>

#include "planner/repair/repair_mesh.h"
#include "planner/units.h"

namespace flexcast {

/// Options of the repair stage (`plan --repair` uses it): its files and the repair's options.
struct RepairStageOptions {
  std::string mesh;                      ///< the mesh to repair, as named in the report
  std::string output;                    ///< the repaired mesh to write (mm)
  LengthUnit unit = LengthUnit::kMetre;  ///< the mesh file's unit
  double size_mm = 0;                    ///< scale the largest dimension to this, mm (0: as read)
  RepairOptions repair;                  ///< the repair (defaults in RepairOptions)
  std::filesystem::path json;            ///< write the report as JSON here (empty: none)
  std::FILE* report = nullptr;           ///< the result for people (stdout in the CLI)
};

/// What the repair stage did.
struct RepairStageResult {
  RepairResult repair;  ///< repaired or not (then `repair.failure` says why), with the counts
  std::string json;     ///< the report as JSON text
};

/// Runs the repair stage: writes `output` when the mesh could be repaired, and `json`.
RepairStageResult run_repair_stage(const RepairStageOptions& options);

}  // namespace flexcast

namespace flexcast::cli {

/// Runs the repair subcommand on argv[first..]; returns the process exit code (0, 1 or 2).
int run_repair_command(int argc, char** argv, int first);

/// The report `--json` prints: counts before and after, changes, holes, volumes, deviation.
nlohmann::json repair_report_json(const RepairResult& result, const RepairOptions& options);

}  // namespace flexcast::cli
