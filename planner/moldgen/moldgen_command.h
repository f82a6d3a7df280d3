#pragma once
// The moldgen stage (`flexmold moldgen cut_layout.json MESH -o flexmold.stl [options]`): refuses a
// layout that is not removable, runs MoldGen and writes the mold, its 3MF and flexmold.json.
// run_moldgen_stage is the library call (`plan` uses it); run_moldgen_command parses the command
// line into MoldgenStageOptions, runs it and returns the exit code.

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "planner/moldgen/mold_generator.h"

namespace flexcast {

/// Options of the moldgen stage: its files and MoldGen's options (defaults in MoldOptions).
struct MoldgenStageOptions {
  std::filesystem::path layout;  ///< cut_layout.json from the unfold stage
  std::filesystem::path mesh;    ///< the mesh it was made on, in its file units (the layout scales)
  std::filesystem::path output;  ///< flexmold.stl; flexmold.json (and .3mf) are written beside it
  MoldOptions mold;              ///< MoldGen's options
  bool write_3mf = true;         ///< also write OUTPUT.3mf (material named)
  bool accept_infeasible =
      false;                    ///< build from a layout that is not removable (else NotRemovable)
  std::FILE* report = nullptr;  ///< the result for people (stdout in the CLI; nullptr: none)
};

/// What the moldgen stage made.
struct MoldgenStageResult {
  MoldResult mold;                             ///< the mold and its numbers
  std::filesystem::path summary;               ///< flexmold.json written
  std::filesystem::path threemf;               ///< the 3MF written (empty: none)
  std::vector<std::string> accepted_refusals;  ///< why the layout is not removable, if accepted
};

/// Runs the moldgen stage; NotRemovable for a layout that is not removable (unless accepted),
/// InvalidOption for an option out of range, InvalidMold when the mold fails its own check.
MoldgenStageResult run_moldgen_stage(const MoldgenStageOptions& options);

}  // namespace flexcast

namespace flexcast::cli {

/// Runs the moldgen subcommand on argv[first..]; returns the process exit code (0, 1 or 2).
int run_moldgen_command(int argc, char** argv, int first);

}  // namespace flexcast::cli
