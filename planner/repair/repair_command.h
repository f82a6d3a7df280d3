#pragma once
// `flexmold repair MESH -o FIXED [--units U] [--size-mm L] [--voxel-mm V] [--max-deviation-mm D]
// [--keep-components] [--json] [--report FILE]`: exit 0 repaired (FIXED written, in mm), 1 usage
// or I/O error, 2 the mesh cannot be repaired (FIXED not written; the reason on stderr).

#include <nlohmann/json_fwd.hpp>
#include <string>

#include "planner/repair/repair_mesh.h"

namespace flexcast::cli {

/// Runs the repair subcommand on argv[first..]; returns the process exit code (0, 1 or 2).
int run_repair_command(int argc, char** argv, int first);

/// The report `--json` prints: counts before and after, changes, holes, volumes, deviation.
nlohmann::json repair_report_json(const RepairResult& result, const RepairOptions& options);

}  // namespace flexcast::cli
