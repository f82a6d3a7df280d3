#include "planner/pipeline/plan_command.h"

#include <cstdio>
#include <filesystem>

#include "planner/cli/arguments.h"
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

constexpr const char* kUsage =
    "usage: flexmold plan MESH -o DIR [--units auto|m|cm|mm] [--size-mm L] [--patches N]\n"
    "       [--max-stretch S] [--thickness-mm T] [--voxel-mm V] [--gap-mm G] [--mesh-error-mm E] "
    "[--resin NAME]\n"
    "       [--threads N] [--force] [--repair]";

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

// The command line's options; every default is PlanOptions' (the stages' own).
PlanOptions parse_plan_options(const Arguments& args) {
  validate_plan_options(args);
  PlanOptions o;
  o.mesh = args.positionals().front();
  o.dir = args.get("-o", "");
  o.unit = parse_length_unit(args.get("--units", "m"));
  o.size_mm = args.number("--size-mm", o.size_mm);
  o.patches = static_cast<std::size_t>(args.number("--patches", 0));
  o.max_stretch = args.number("--max-stretch", o.max_stretch);
  o.threads = static_cast<int>(args.number("--threads", o.threads));
  o.shell_thickness_mm = args.number("--thickness-mm", o.shell_thickness_mm);
  o.voxel_mm = args.number("--voxel-mm", o.voxel_mm);
  o.cut_gap_mm = args.number("--gap-mm", o.cut_gap_mm);
  o.mesh_error_mm = args.number("--mesh-error-mm", o.mesh_error_mm);
  o.resin = args.get("--resin", o.resin);
  o.force = args.has("--force");
  o.repair = args.has("--repair");
  return o;
}

// A failed stage on stderr; a layout that is not removable is named piece by piece, with the
// stretch and the limit, from the cut_layout.json the Unfolder wrote for the user to look at.
void report_failed_stage(const PlanResult& r, const Arguments& args) {
  if (r.failed_stage == "check" && r.exit_code == kExitInvalidMesh)
    std::fprintf(stderr,
                 "flexmold plan: the mesh fails the check; repair it with\n  flexmold repair "
                 "%s -o repaired.ply --units %s\nor run plan again with --repair\n",
                 args.positionals().front().c_str(), args.get("--units", "m").c_str());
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
  Arguments args;
  args.option("-o")
      .option("--units")
      .option("--size-mm")
      .option("--patches")
      .option("--max-stretch")
      .option("--thickness-mm")
      .option("--voxel-mm")
      .option("--gap-mm")
      .option("--mesh-error-mm")
      .option("--resin")
      .option("--threads")
      .flag("--force")
      .flag("--repair");
  args.parse(argc, argv, first);
  if (args.positionals().size() != 1 || args.get("-o", "").empty())
    throw UsageError(
        std::string(args.positionals().empty() ? "no mesh given" : "one mesh at a time") +
        (args.get("-o", "").empty() ? " and no -o DIR" : "") + "\n" + kUsage);
  const PlanOptions options = parse_plan_options(args);
  // Without --units or --size-mm a mesh far outside the usual size in metres is refused with the
  // unit that fits (plan_preflight.h), before the job folder is made.
  const bool guard = args.get("--units", "").empty() && options.size_mm == 0;
  ConsoleProgress progress(
      guard, args.positionals().front(),
      "flexmold plan " + args.positionals().front() + " -o " + args.get("-o", ""));
  const PlanResult r = plan(options, progress);
  if (r.exit_code != kExitOk) {
    report_failed_stage(r, args);
    return r.exit_code;
  }
  std::printf("%s", plan_summary(r.dir).c_str());
  return kExitOk;
}

}  // namespace flexcast::cli
