#include "planner/pipeline/plan_command.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>

#include "planner/check/mesh_check.h"
#include "planner/cli/arguments.h"
#include "planner/cli/check_command.h"
#include "planner/errors.h"
#include "planner/io/cut_layout.h"
#include "planner/io/mesh_reader.h"
#include "planner/moldgen/moldgen_command.h"
#include "planner/patchgen/patchgen_command.h"
#include "planner/pipeline/plan_preflight.h"
#include "planner/pipeline/plan_report.h"
#include "planner/pipeline/plan_stages.h"
#include "planner/pipeline/plan_summary.h"
#include "planner/recipe/recipe_command.h"
#include "planner/repair/repair_command.h"
#include "planner/supportgen/supportgen_command.h"
#include "planner/unfolder/feasibility_gate.h"
#include "planner/unfolder/unfold_command.h"
#include "planner/units.h"

namespace flexcast::cli {
namespace {

constexpr const char* kUsage =
    "usage: flexmold plan MESH -o DIR [--units auto|m|cm|mm] [--size-mm L] [--patches N]\n"
    "       [--max-stretch S] [--thickness-mm T] [--voxel-mm V] [--gap-mm G] [--mesh-error-mm E] "
    "[--resin NAME]\n"
    "       [--threads N] [--force] [--repair]";

using StageRunner = int (*)(int, char**, int);

const std::map<std::string, StageRunner>& runners() {
  static const std::map<std::string, StageRunner> table = {
      {"check", run_check_command},       {"repair", run_repair_command},
      {"patchgen", run_patchgen_command}, {"unfold", run_unfold_command},
      {"moldgen", run_moldgen_command},   {"supportgen", run_supportgen_command},
      {"recipe", run_recipe_command}};
  return table;
}

int run_stage(const PlanStage& stage) {
  std::vector<std::string> words = {"flexmold", stage.name};
  words.insert(words.end(), stage.arguments.begin(), stage.arguments.end());
  words.insert(words.end(), stage.untracked_arguments.begin(), stage.untracked_arguments.end());
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  std::fflush(stdout);
  const int code = runners().at(stage.name)(static_cast<int>(words.size()), argv.data(), 2);
  std::fflush(stdout);
  return code;
}

void progress(std::size_t done, std::size_t total, const std::string& name, const char* state) {
  const int width = 28, filled = static_cast<int>(width * done / total);
  std::printf("plan [%.*s%*s] %zu/%zu %-10s %s\n", filled, "############################",
              width - filled, "", done, total, name.c_str(), state);
  std::fflush(stdout);
}

// Numbers passed to a stage as text carry every digit, so the stage computes with the same double.
std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// A failed stage on stderr; a layout that is not removable is named piece by piece, with the
// stretch and the limit, from the cut_layout.json the Unfolder wrote for the user to look at.
void report_failed_stage(const PlanStage& stage, const std::filesystem::path& dir, int code) {
  if (code == kExitNotRemovable && stage.name == "unfold") {
    const std::filesystem::path layout_file = dir / "cut_layout.json";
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
      stage.name.c_str(), code);
}

// The stages of a plan, each with its arguments, inputs and outputs in the job folder `dir`.
// With `repairing`, a repair stage comes first and `mesh` becomes the repaired mesh (mm).
std::vector<PlanStage> plan_stages(const Arguments& args, const std::filesystem::path& dir,
                                   bool repairing, std::filesystem::path& mesh,
                                   std::vector<std::string> unit_args, std::string scale) {
  auto in_dir = [&](const char* name) { return (dir / name).string(); };
  std::vector<PlanStage> stages;
  // --repair: a mesh that fails the check is repaired first, into DIR/repaired.ply (mm), and every
  // later stage reads that.
  if (repairing) {
    PlanStage s{"repair",
                {mesh.string(), "-o", in_dir("repaired.ply"), "--report", in_dir("repair.json")},
                {mesh},
                {in_dir("repaired.ply"), in_dir("repair.json")}};
    s.arguments.insert(s.arguments.end(), unit_args.begin(), unit_args.end());
    stages.push_back(s);
    mesh = in_dir("repaired.ply");
    unit_args = {"--units", "mm"};
    scale = "1";
  }
  {
    PlanStage s{
        "check", {mesh.string(), "-o", in_dir("check.json")}, {mesh}, {in_dir("check.json")}};
    s.arguments.insert(s.arguments.end(), unit_args.begin(), unit_args.end());
    stages.push_back(s);
  }
  {
    PlanStage s{"patchgen",
                {mesh.string(), "-o", in_dir("patches.ply"), "--png", in_dir("patches.png")},
                {mesh},
                {in_dir("patches.ply"), in_dir("patches.png")}};
    s.arguments.insert(s.arguments.end(), unit_args.begin(), unit_args.end());
    if (args.get("--patches", "") != "")
      s.arguments.insert(s.arguments.end(), {"--patches", args.get("--patches", "")});
    stages.push_back(s);
  }
  {
    PlanStage s{"unfold",
                {in_dir("patches.ply"), "-o", in_dir("cut_layout.json"), "--mesh", mesh.string(),
                 "--scale-to-mm", scale, "--png", in_dir("cut_layout.png"), "--stretch-png",
                 in_dir("stretch.png")},
                {in_dir("patches.ply")},
                {in_dir("cut_layout.json"), in_dir("cut_layout_history.csv"),
                 in_dir("cut_layout_history.png")}};
    if (args.get("--max-stretch", "") != "")
      s.arguments.insert(s.arguments.end(), {"--max-stretch", args.get("--max-stretch", "")});
    if (args.get("--threads", "") != "")
      s.untracked_arguments = {"--threads", args.get("--threads", "")};
    stages.push_back(s);
  }
  {
    PlanStage s{"moldgen",
                {in_dir("cut_layout.json"), mesh.string(), "-o", in_dir("flexmold.stl")},
                {in_dir("cut_layout.json"), mesh},
                {in_dir("flexmold.stl"), in_dir("flexmold.json")}};
    for (const char* o : {"--thickness-mm", "--voxel-mm", "--gap-mm", "--mesh-error-mm"})
      if (args.get(o, "") != "") s.arguments.insert(s.arguments.end(), {o, args.get(o, "")});
    stages.push_back(s);
  }
  stages.push_back({"supportgen",
                    {in_dir("flexmold.stl"), "-o", in_dir("support.stl"), "--gcode",
                     in_dir("support.gcode"), "--name", mesh.stem().string()},
                    {in_dir("flexmold.stl"), in_dir("flexmold.json")},
                    {in_dir("support.stl"), in_dir("support.gcode")}});
  {
    PlanStage s{"recipe",
                {in_dir("flexmold.json"), "-o", in_dir("recipe.json")},
                {in_dir("flexmold.json")},
                {in_dir("recipe.json")}};
    if (args.get("--resin", "") != "")
      s.arguments.insert(s.arguments.end(), {"--resin", args.get("--resin", "")});
    stages.push_back(s);
  }

  return stages;
}

// Runs the stages that are not up to date, stamping each; returns the first failing exit code.
int run_plan_stages(const std::vector<PlanStage>& stages, const std::filesystem::path& dir,
                    const Arguments& args, const std::string& units) {
  const std::size_t total = stages.size() + 1;
  for (std::size_t i = 0; i < stages.size(); ++i) {
    const PlanStage& stage = stages[i];
    const std::string fingerprint = stage_fingerprint(stage);
    if (!args.has("--force") && stage_is_current(stage, dir, fingerprint)) {
      progress(i + 1, total, stage.name, "up to date (inputs unchanged)");
      continue;
    }
    std::filesystem::remove(dir / ".stamps" / stage.name);
    progress(i, total, stage.name, "running");
    const auto t0 = std::chrono::steady_clock::now();
    const int code = run_stage(stage);
    if (code != kExitOk) {
      if (stage.name == "check" && code == kExitInvalidMesh)
        std::fprintf(stderr,
                     "flexmold plan: the mesh fails the check; repair it with\n  flexmold repair "
                     "%s -o repaired.ply "
                     "--units %s\nor run plan again with --repair\n",
                     args.positionals().front().c_str(), units.c_str());
      report_failed_stage(stage, dir, code);
      return code;
    }
    stamp_stage(stage, dir, fingerprint);
    char took[64];
    std::snprintf(took, sizeof took, "done in %.1f s",
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    progress(i + 1, total, stage.name, took);
  }
  return kExitOk;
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
  validate_plan_options(args);
  // Paths are made absolute and normal once, so the stamps do not depend on how they were typed.
  std::filesystem::path mesh =
      std::filesystem::weakly_canonical(std::filesystem::absolute(args.positionals().front()));
  const std::filesystem::path dir =
      std::filesystem::weakly_canonical(std::filesystem::absolute(args.get("-o", "")));

  // The unit decision is made once here and passed to every stage that reads the mesh. The
  // mesh is read before the job folder is made, so a missing input leaves nothing behind.
  const std::string units = args.get("--units", "m");
  const double size_mm = args.number("--size-mm", 0);
  ReadMeshResult read = read_mesh(mesh);
  if (args.get("--units", "").empty() && size_mm == 0) {
    std::string command =
        "flexmold plan " + args.positionals().front() + " -o " + args.get("-o", "");
    check_default_unit_size(bounding_box(read.mesh).size().maxCoeff(), args.positionals().front(),
                            command);
  }
  prepare_job_folder(dir, args.has("--force"));
  const UnitConversion conversion =
      convert_to_mm_in_place(read.mesh, parse_length_unit(units), size_mm, read.declared_units);
  const std::string scale = number(conversion.scale_to_mm);
  std::vector<std::string> unit_args = {"--units", std::string(unit_name(conversion.unit))};
  if (size_mm > 0)
    unit_args = {"--units", std::string(unit_name(conversion.unit)), "--size-mm", number(size_mm)};

  const bool repairing = args.has("--repair") && !run_mesh_check(read.mesh).valid();
  const std::vector<PlanStage> stages = plan_stages(args, dir, repairing, mesh, unit_args, scale);
  const std::size_t total = stages.size() + 1;
  const auto start = std::chrono::steady_clock::now();
  if (const int code = run_plan_stages(stages, dir, args, units); code != kExitOk) return code;
  if (repairing) read.mesh = read_mesh(mesh).mesh;  // the repaired mesh, already in mm
  write_plan_report(dir, read.mesh, mesh.string());
  char took[64];
  std::snprintf(took, sizeof took, "wrote report.html (%.1f s in all)",
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  progress(total, total, "report", took);
  std::printf("%s", plan_summary(dir).c_str());
  return kExitOk;
}

}  // namespace flexcast::cli
