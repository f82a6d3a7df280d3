#include "planner/pipeline/plan_command.h"

#include <cstdio>
#include <filesystem>

#include "planner/cli/command_line.h"
#include "planner/cli/option_flags.h"
#include "planner/errors.h"
#include "planner/io/cut_layout.h"
#include "planner/io/mesh_reader.h"
#include "planner/pipeline/plan.h"
#include "planner/pipeline/plan_preflight.h"
#include "planner/pipeline/plan_summary.h"
#include "planner/unfolder/feasibility_gate.h"
#include "planner/unfolder/unfold_command.h"

namespace flexcast::cli {
namespace {

// The plan on the console: a line per stage on stdout, the stages' own lines between them, the
// unfold progress bar and the warnings on stderr.
class ConsoleProgress : public PlanProgress {
 public:
  ConsoleProgress(bool guard_default_unit, std::string mesh, std::string command)
      : guard_(guard_default_unit), mesh_(std::move(mesh)), command_(std::move(command)) {}
  void mesh_read(const IndexedMesh& mesh) override {
    if (guard_) check_default_unit_size(bounding_box(mesh).size().maxCoeff(), mesh_, command_);
  }
  void stage(std::size_t done, std::size_t total, const std::string& name,
             const std::string& state) override {
    const int width = 28, filled = static_cast<int>(width * done / total);
    std::printf("plan [%.*s%*s] %zu/%zu %-10s %s\n", filled, "############################",
                width - filled, "", done, total, name.c_str(), state.c_str());
    std::fflush(stdout);
  }
  std::FILE* report() override { return stdout; }
  std::FILE* log() override { return stderr; }
  void unfold_progress(const UnfoldProgress& p) override { bar_.update(p); }
  void unfold_finished() override { bar_.finish(); }
  void warning(const std::string& name, const std::string& text) override {
    std::fprintf(stderr, "flexmold %s: warning: %s\n", name.c_str(),
                 with_flags("plan", text).c_str());
  }

 private:
  bool guard_;
  std::string mesh_, command_;
  UnfoldProgressBar bar_{false};
};

/// Declares plan's options on `app`: `units` is the --units text (empty: not given, metres with
/// the size guard), the rest lands in `o`.
void add_plan_flags(CLI::App& app, std::string& units, PlanOptions& o) {
  add_input(app, "MESH", o.mesh, "the scan of the artefact (OBJ, PLY, STL, OFF or 3MF)");
  add_output(app, o.dir, "DIR", "the job folder: every stage's files, report.html");
  add_mesh_scale(app, units, o.size_mm, "the scan's unit: auto, m, cm or mm (default m)");
  app.add_option("--patches", o.patches, "PatchGen's initial patches (default: from the size)")
      ->type_name("N")
      ->check(whole_number(1));
  add_number_above(app, "--max-stretch", o.max_stretch, "S",
                   "every piece must come off within this stretch", 1, false, "");
  add_number_above(app, "--thickness-mm", o.shell_thickness_mm, "MM", "mold wall", 0, false, " mm");
  add_number_above(app, "--voxel-mm", o.voxel_mm, "MM",
                   "MoldGen's voxel (0: chosen from gap and wall)", 0, true, " mm (0: choose)");
  add_number_above(app, "--gap-mm", o.cut_gap_mm, "MM", "cut gap at the inner surface", 0, false,
                   " mm");
  add_number_above(app, "--mesh-error-mm", o.mesh_error_mm, "MM",
                   "lean mold mesh: how far it may be from the full one, at most 0.5 (0: full)", 0,
                   true, " mm (0: full resolution)");
  add_number_above(app, "--mesh-tolerance-mm", o.mesh_tolerance_mm, "MM",
                   "lean mold mesh: adaptive contour within this of the full one (0: every voxel's "
                   "triangles; 0.05 recommended)",
                   0, true, " mm (0: every voxel's triangles)");
  app.add_option("--resin", o.resin, "the casting resin (flexmold recipe --list-resins)")
      ->type_name("NAME")
      ->capture_default_str();
  add_whole_number(app, "--threads", o.threads, "N", "unfold's simulation threads (0: all cores)",
                   0, " (0: all cores)");
  app.add_flag("--smooth-cuts", o.smooth_cuts, "unfold: try the cuts as smooth curves");
  app.add_flag("--force", o.force, "rerun every stage; use a folder that is not a job folder");
  app.add_flag("--repair", o.repair, "repair a mesh that fails the check first");
}

// A failed stage on stderr; a layout that is not removable is named piece by piece, with the
// stretch and the limit, from the cut_layout.json the Unfolder wrote for the user to look at.
void report_failed_stage(const PlanResult& r, const PlanOptions& o, const std::string& units) {
  if (r.failed_stage == "check" && r.exit_code == kExitInvalidMesh)
    std::fprintf(stderr,
                 "flexmold plan: the mesh fails the check; repair it with\n  flexmold repair "
                 "%s -o repaired.ply --units %s\nor run plan again with --repair\n",
                 o.mesh.c_str(), units.empty() ? "m" : units.c_str());
  if (r.exit_code == kExitNotRemovable && r.failed_stage == "unfold") {
    const std::filesystem::path layout_file = r.dir / "cut_layout.json";
    std::string why = "the layout is not removable";
    if (std::filesystem::exists(layout_file))
      why = not_removable_message(read_cut_layout(layout_file));
    std::fprintf(
        stderr,
        "flexmold plan: stage unfold: not removable (exit 3): %s; see %s. The mold was not built; "
        "use more patches (--patches) or a higher --max-stretch and run plan again\n",
        why.c_str(), layout_file.string().c_str());
    return;
  }
  std::fprintf(
      stderr,
      "flexmold plan: stage %s failed (exit %d); fix the cause and run plan again to resume\n",
      r.failed_stage.c_str(), r.exit_code);
}

}  // namespace

int run_plan_command(int argc, char** argv, int first) {
  const auto app = command_app("plan", "Every stage, resumable, with report.html.");
  std::string units;
  PlanOptions options;
  add_plan_flags(*app, units, options);
  parse_command_line(*app, argc, argv, first);
  options.unit = parse_length_unit(units.empty() ? "m" : units);
  validate_plan_options(options);
  // Without --units or --size-mm a mesh far outside the usual size in metres is refused with the
  // unit that fits (plan_preflight.h), before the job folder is made.
  const bool guard = units.empty() && options.size_mm == 0;
  const std::string mesh = options.mesh.string();
  ConsoleProgress progress(guard, mesh, "flexmold plan " + mesh + " -o " + options.dir.string());
  const PlanResult r = plan(options, progress);
  if (r.exit_code != kExitOk) {
    report_failed_stage(r, options, units);
    return r.exit_code;
  }
  std::printf("%s", plan_summary(r.dir).c_str());
  return kExitOk;
}

}  // namespace flexcast::cli
