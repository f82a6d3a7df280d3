#pragma once
// `plan` as a library call: every stage of the pipeline on one mesh, into a job folder, resumable.
// The `flexmold plan` command parses its command line into PlanOptions, calls plan() and prints;
// a test or the cell daemon calls plan() without a shell.
//
//   read the mesh, decide its unit ─► prepare DIR ─► [repair] ─► check ─► patchgen ─► unfold
//        ─► moldgen ─► supportgen ─► recipe ─► report.html
//   (each stage: inputs + options hashed ─► stamp in DIR/.stamps matches and outputs exist?
//    ─► skip : run it as a library call (run_*_stage), then stamp)

#include <cstddef>
#include <cstdio>
#include <filesystem>
#include <string>

#include "planner/moldgen/mold_generator.h"
#include "planner/recipe/casting_recipe.h"
#include "planner/unfolder/unfolder.h"
#include "planner/units.h"

namespace flexcast {

/// Options of a plan; every default is the stage's own.
struct PlanOptions {
  std::filesystem::path mesh;            ///< the scan (made absolute and normal by plan)
  std::filesystem::path dir;             ///< the job folder (made absolute and normal by plan)
  LengthUnit unit = LengthUnit::kMetre;  ///< the scan's unit (kAuto: inferred)
  double size_mm = 0;                    ///< scale the largest dimension to this, mm (0: as read)
  std::size_t patches = 0;               ///< PatchGen's patch count (0: automatic)
  double max_stretch = UnfoldOptions{}.max_stretch;  ///< the mold's stretch limit
  int threads = 0;  ///< unfold's simulation threads (0: all cores; does not change the result)
  double shell_thickness_mm = MoldOptions{}.shell_thickness_mm;  ///< mold wall, mm
  double voxel_mm = MoldOptions{}.voxel_mm;            ///< MoldGen's voxel, mm (0: chosen)
  double cut_gap_mm = MoldOptions{}.cut_gap_mm;        ///< cut gap at the inner surface, mm
  double mesh_error_mm = MoldOptions{}.mesh_error_mm;  ///< lean mold mesh bound, mm (0: off)
  double mesh_tolerance_mm = MoldOptions{}.mesh_tolerance_mm;  ///< adaptive contour bound, mm
  std::string resin = RecipeOptions{}.resin;                   ///< the casting resin's name
  bool smooth_cuts = false;  ///< unfold tries the cuts as smooth curves (UnfoldStageOptions)
  bool force = false;        ///< rerun every stage, and use a folder that is not a job folder
  bool repair = false;  ///< a mesh that fails the check is repaired first (DIR/repaired.ply, mm)
};

/// Where a plan is, for the one who called it. Every method does nothing by default.
class PlanProgress {
 public:
  virtual ~PlanProgress() = default;
  /// The mesh is read, in its file's units, before the job folder is made; may throw to stop.
  virtual void mesh_read(const IndexedMesh& /*mesh_in_file_units*/) {}
  /// Stage `name` is `state` ("running", "up to date (inputs unchanged)", "done in 2.0 s");
  /// `done` of `total` steps (the stages and the report) are finished.
  virtual void stage(std::size_t /*done*/, std::size_t /*total*/, const std::string& /*name*/,
                     const std::string& /*state*/) {}
  /// Where the stages write their lines for people (nullptr: nowhere).
  virtual std::FILE* report() { return nullptr; }
  /// Where the stages write notes and defects (nullptr: nowhere).
  virtual std::FILE* log() { return nullptr; }
  /// The Unfolder's progress, after every step.
  virtual void unfold_progress(const UnfoldProgress& /*progress*/) {}
  /// The Unfolder and the verification are done.
  virtual void unfold_finished() {}
  /// A warning of stage `name` (option fields named as in the options structs).
  virtual void warning(const std::string& /*name*/, const std::string& /*text*/) {}
};

/// What a plan made.
struct PlanResult {
  int exit_code = 0;           ///< ExitCode: 0, or the failing stage's (2 invalid, 3 not removable)
  std::string failed_stage;    ///< the stage that failed (empty: none)
  std::filesystem::path dir;   ///< the job folder
  std::filesystem::path mesh;  ///< the mesh the stages read (DIR/repaired.ply when repaired)
  bool repaired = false;       ///< the repair stage ran before the check
  std::size_t stages_run = 0;  ///< stages run this time
  std::size_t stages_skipped = 0;  ///< stages up to date
  std::size_t pieces = 0;          ///< mold pieces of the cut layout
  double max_stretch = 0;          ///< the layout's stretch (verified when it was)
  bool feasible = false;           ///< the layout is removable
  double cast_volume_ml = 0;       ///< cavity, pour channel and vents (recipe.json)
  double pour_volume_ml = 0;       ///< resin to mix, with the cup's waste (recipe.json)
};

/// Runs the stages of `options` that are not up to date into `options.dir` and writes
/// report.html. A stage that fails as the user must see (an invalid mesh, a layout that is not
/// removable) ends the plan with its exit code in the result; anything else throws PlannerError.
PlanResult plan(const PlanOptions& options, PlanProgress& progress);

}  // namespace flexcast
