#pragma once
// The check stage: `flexmold check MESH [--units auto|m|cm|mm] [--size-mm L] [--json]`, and
// `flexmold check --mold FILE`: a mold output, whose several pieces are listed with their volumes.
// run_check_stage is the library call (`plan` uses it); run_check_command parses the command line
// into CheckStageOptions and runs it.

#include <cstdio>
#include <filesystem>
#include <string>

#include "planner/check/mesh_check.h"
#include "planner/units.h"

namespace flexcast {

/// Options of the check stage.
struct CheckStageOptions {
  std::string mesh;                      ///< the mesh to check, as named in the report
  LengthUnit unit = LengthUnit::kMetre;  ///< its unit (a mold's: millimetres)
  double size_mm = 0;                    ///< scale the largest dimension to this, mm (0: as read)
  bool mold = false;                     ///< a mold: several components allowed and listed
  bool find_self_intersections = true;   ///< look for faces that cross
  std::filesystem::path json;            ///< write the report as JSON here (empty: none)
  std::FILE* report = nullptr;           ///< the result for people (stdout in the CLI)
  std::FILE* defects = nullptr;          ///< one line per defect (stderr in the CLI)
};

/// What the check stage found.
struct CheckStageResult {
  MeshCheckResult check;  ///< counts, findings; check.valid() says whether the mesh is usable
  std::string json;       ///< the report as JSON text (what `json` holds)
};

/// Runs the check stage: reads and checks the mesh, writes `json` when asked.
CheckStageResult run_check_stage(const CheckStageOptions& options);

}  // namespace flexcast

namespace flexcast::cli {

/// Runs the check subcommand on argv[first..]; returns the process exit code (0, 1 or 2).
int run_check_command(int argc, char** argv, int first);

}  // namespace flexcast::cli
