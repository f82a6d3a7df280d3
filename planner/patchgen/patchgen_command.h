#pragma once
// The patchgen stage (`flexmold patchgen MESH -o patches.ply [--layout vsa|voronoi] ...`): reads
// the mesh in its units, runs PatchGen and writes patches.ply and the pictures asked for.
// run_patchgen_stage is the library call (`plan` uses it); run_patchgen_command parses the command
// line into PatchgenStageOptions, runs it and prints the result.

#include <cstdio>
#include <filesystem>
#include <string>

#include "planner/patchgen/patchgen.h"
#include "planner/units.h"

namespace flexcast {

/// Options of the patchgen stage: its files, the mesh's units and PatchGen's options.
struct PatchgenStageOptions {
  std::filesystem::path mesh;             ///< the input mesh, in `unit`
  std::filesystem::path output;           ///< patches.ply to write (mm)
  LengthUnit unit = LengthUnit::kMetre;   ///< the mesh file's unit (the seed's: metres)
  double size_mm = 0;                     ///< scale the largest dimension to this, mm (0: as read)
  PatchGenOptions patchgen;               ///< PatchGen; its merge angle comes from merge_angle_deg
  double merge_angle_deg = 180.0 / 16.0;  ///< merge neighbours whose normals differ less, degrees
  std::filesystem::path cuts;             ///< also write the patches as a cut layout (empty: none)
  std::filesystem::path png;              ///< a picture of the patches (empty: none)
  std::filesystem::path stretch_png;      ///< a picture of each face's stretch (empty: none)
  std::filesystem::path frames_dir;       ///< frames of the worst patch's extraction (empty: none)
  std::FILE* report = nullptr;  ///< the result for people (stdout in the CLI; nullptr: none)
};

/// What the patchgen stage made.
struct PatchgenStageResult {
  PatchGenResult patchgen;   ///< the layout and its numbers
  UnitConversion units;      ///< how the mesh was read
  double cut_length_mm = 0;  ///< total length of the patch boundaries
  double seconds = 0;        ///< PatchGen's wall clock
};

/// Runs the patchgen stage; InvalidOption for an option out of range.
PatchgenStageResult run_patchgen_stage(const PatchgenStageOptions& options);

}  // namespace flexcast

namespace flexcast::cli {

/// Runs the patchgen subcommand on argv[first..]; returns the process exit code (0, 1 or 2).
int run_patchgen_command(int argc, char** argv, int first);

}  // namespace flexcast::cli
