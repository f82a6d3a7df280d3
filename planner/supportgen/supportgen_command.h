#pragma once
// The supportgen stage (`flexmold supportgen flexmold.stl -o support.stl [--gcode support.gcode]
// ...`): the PLA cradle of a mold, kept clear of its openings (flexmold.json), and its G-code.
// run_supportgen_stage is the library call (`plan` uses it); run_supportgen_command parses the
// command line into SupportgenStageOptions and runs it.

#include <cstdio>
#include <filesystem>
#include <string>

#include "planner/supportgen/prusa_slicer.h"
#include "planner/supportgen/support_generator.h"

namespace flexcast {

/// Options of the supportgen stage: its files and SupportGen's options (defaults in
/// SupportOptions).
struct SupportgenStageOptions {
  std::filesystem::path mold;    ///< flexmold.stl (its flexmold.json beside it, if there)
  std::filesystem::path output;  ///< support.stl to write
  std::filesystem::path gcode;   ///< support.gcode, sliced by PrusaSlicer (empty: not sliced)
  std::string profile;           ///< PrusaSlicer profile (empty: the bundled one)
  std::string label;             ///< text on the support (empty: the mold's name in capitals)
  SupportOptions support;        ///< SupportGen; its openings and label are filled in here
  std::FILE* report = nullptr;   ///< the result for people (stdout in the CLI; nullptr: none)
};

/// What the supportgen stage made.
struct SupportgenStageResult {
  SupportResult support;  ///< the cradle and its numbers
  SliceResult slice;      ///< the G-code's numbers (when sliced)
};

/// Runs the supportgen stage.
SupportgenStageResult run_supportgen_stage(const SupportgenStageOptions& options);

}  // namespace flexcast

namespace flexcast::cli {

/// Runs the supportgen subcommand on argv[first..]; returns the process exit code (0, 1 or 2).
int run_supportgen_command(int argc, char** argv, int first);

}  // namespace flexcast::cli
