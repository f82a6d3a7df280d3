#pragma once
// The unfold stage (`flexmold unfold patches.ply -o cut_layout.json ...`): the Unfolder on
// PatchGen's layout, the verification on a remesh, the feasibility gate, and the files MoldGen and
// the report read. run_unfold_stage is the library call (`plan` uses it); run_unfold_command parses
// the command line into UnfoldStageOptions, runs it and prints the result.

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "planner/io/cut_layout.h"
#include "planner/unfolder/layout_verification.h"
#include "planner/unfolder/retry_policy.h"
#include "planner/unfolder/simulation_resolution.h"
#include "planner/unfolder/unfolder.h"

namespace flexcast {

/// The unfold stage's simulation of each piece: ExtractionOptions{} with 20 projective-dynamics
/// iterations per step, twice PatchGen's 10. On the 4 mm copy the pieces are small enough to
/// afford it, and a better converged step stretches less where a piece is stuck (fertility and
/// gargo reach one piece at 20, two at 10).
ExtractionOptions unfold_extraction_options();

/// Options of the unfold stage: its files and every option with the default the CLI also uses.
struct UnfoldStageOptions {
  std::filesystem::path patches;  ///< input: PatchGen's patches.ply (mm)
  std::filesystem::path output;   ///< cut_layout.json to write
  std::string mesh_file;          ///< the mesh the layout names for MoldGen (empty: `patches`)
  double scale_to_mm = 1;         ///< the mesh file's units to mm, recorded for MoldGen
  UnfoldOptions unfold;           ///< the Unfolder: limit, threads, progress
  ExtractionOptions extraction = unfold_extraction_options();  ///< the simulation of each piece
  RetryPolicy retry;  ///< finer copies, the other copy and the gentle pull
  double verify_edge_mm = VerificationOptions{}.edge_mm;  ///< verification remesh, mm (0: none)
  bool smooth_cuts = false;  ///< try the cuts as smooth curves (kept only when they verify)
  std::filesystem::path history_csv;   ///< the record of the run (empty: OUTPUT_history.csv)
  std::filesystem::path history_plot;  ///< its plot (empty: OUTPUT_history.png)
  std::filesystem::path layout_png;    ///< a picture of the kept cuts (empty: none)
  std::filesystem::path stretch_png;   ///< a picture of each face's stretch (empty: none)
  std::FILE* log = nullptr;            ///< progress notes (stderr in the CLI; nullptr: none)
  std::FILE* report = nullptr;         ///< the result for people (stdout in the CLI; nullptr: none)
  std::function<void(const std::string&)> on_warning;  ///< each warning, naming option fields
  std::function<void()> on_finished;  ///< the optimisation and verification are done (may be empty)
};

/// What the unfold stage made.
struct UnfoldStageResult {
  CutLayout layout;                    ///< as written to `output` (its `feasible` is the gate)
  ResolutionRun run;                   ///< the Unfolder's result on the copy that was kept
  std::size_t candidate_cuts = 0;      ///< polylines of PatchGen's layout
  std::size_t layout_faces = 0;        ///< faces of the patch layout
  double seconds = 0;                  ///< optimisation and verification, wall clock
  std::filesystem::path history_csv;   ///< written
  std::filesystem::path history_plot;  ///< written
};

/// Runs the unfold stage: writes `output` (also when not feasible, for the user to look at), the
/// history and the pictures asked for; UsageError/InvalidOption for an option out of range.
UnfoldStageResult run_unfold_stage(const UnfoldStageOptions& options);

}  // namespace flexcast

namespace flexcast::cli {

/// The unfold progress on stderr: redrawn in place on a terminal (at most 10 times a second), and
/// one line every 5 s in a log, so `plan` shows that the minute-long stage is moving.
class UnfoldProgressBar {
 public:
  /// A bar that prints nothing when `quiet`.
  explicit UnfoldProgressBar(bool quiet);
  /// Shows `progress` (rate-limited).
  void update(const UnfoldProgress& progress);
  /// Ends the bar's line on a terminal.
  void finish();

 private:
  bool quiet_, tty_;
  bool printed_ = false;
  std::chrono::steady_clock::time_point last_;
};

/// Runs the unfold subcommand on argv[first..]; returns the process exit code.
int run_unfold_command(int argc, char** argv, int first);

}  // namespace flexcast::cli
