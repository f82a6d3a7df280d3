#include "planner/pipeline/plan.h"

#include <charconv>
#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>
#include <vector>

#include "planner/cli/check_command.h"
#include "planner/cli/report_stream.h"
#include "planner/errors.h"
#include "planner/io/cut_layout.h"
#include "planner/io/mesh_reader.h"
#include "planner/moldgen/moldgen_command.h"
#include "planner/patchgen/patchgen_command.h"
#include "planner/pipeline/plan_preflight.h"
#include "planner/pipeline/plan_report.h"
#include "planner/pipeline/plan_stages.h"
#include "planner/recipe/recipe_command.h"
#include "planner/repair/repair_command.h"
#include "planner/supportgen/supportgen_command.h"
#include "planner/unfolder/unfold_command.h"

namespace flexcast {
namespace {

// Every digit of a number the plan computed (the unit's scale, the size), as the stamps record it.
std::string every_digit(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// The shortest text that reads back as `v`: an option as a user would type it.
std::string shortest(double v) {
  char buf[32];
  const auto end = std::to_chars(buf, buf + sizeof buf, v).ptr;
  return std::string(buf, end);
}

// The plan's decisions every stage shares: the paths, the mesh the stages read and its unit.
struct PlanContext {
  PlanContext(const PlanOptions& o, PlanProgress& p) : options(o), progress(p) {}
  const PlanOptions& options;
  PlanProgress& progress;
  std::filesystem::path dir, mesh;       // absolute and normal
  LengthUnit unit = LengthUnit::kMetre;  // the unit the mesh is read in (never kAuto)
  double size_mm = 0;                    // 0 once repaired (the repaired mesh is in mm)
  double scale_to_mm = 1;                // the mesh file's units to mm
  std::string in_dir(const char* name) const { return (dir / name).string(); }
  // --units U [--size-mm L], as the stamps record the unit decision.
  std::vector<std::string> unit_arguments() const {
    std::vector<std::string> a = {"--units", std::string(unit_name(unit))};
    if (size_mm > 0) a.insert(a.end(), {"--size-mm", every_digit(size_mm)});
    return a;
  }
};

void append(std::vector<std::string>& to, const std::vector<std::string>& more) {
  to.insert(to.end(), more.begin(), more.end());
}

// An option differing from its default is recorded in the stamp, as `flexmold NAME` takes it.
void record_if_set(std::vector<std::string>& arguments, const char* flag, double value,
                   double fallback) {
  if (value != fallback) append(arguments, {flag, shortest(value)});
}

PlanStage repair_stage(PlanContext& c) {
  PlanStage s{
      "repair",
      {c.mesh.string(), "-o", c.in_dir("repaired.ply"), "--report", c.in_dir("repair.json")},
      {c.mesh},
      {c.in_dir("repaired.ply"), c.in_dir("repair.json")}};
  append(s.arguments, c.unit_arguments());
  RepairStageOptions o;
  o.mesh = c.mesh.string();
  o.output = c.in_dir("repaired.ply");
  o.json = c.in_dir("repair.json");
  o.unit = c.unit;
  o.size_mm = c.size_mm;
  o.report = c.progress.report();
  s.run = [o, &c] {
    const RepairStageResult r = run_repair_stage(o);
    if (!r.repair.repaired) {
      say(c.progress.log(), "%s: cannot repair: %s\n", o.mesh.c_str(), r.repair.failure.c_str());
      return static_cast<int>(kExitInvalidMesh);
    }
    say(o.report, "repaired: wrote %s in millimetres (read it with --units mm)\n",
        o.output.c_str());
    return static_cast<int>(kExitOk);
  };
  // Every later stage reads the repaired mesh, in mm.
  c.mesh = c.in_dir("repaired.ply");
  c.unit = LengthUnit::kMillimetre;
  c.size_mm = 0;
  c.scale_to_mm = 1;
  return s;
}

// The run of a stage whose library call throws when it fails: exit 0 once it returns.
template <typename Options, typename Result>
std::function<int()> exit_ok_after(Result (*run)(const Options&), Options o) {
  return [run, o = std::move(o)] {
    run(o);
    return kExitOk;
  };
}

PlanStage check_stage(const PlanContext& c) {
  PlanStage s{
      "check", {c.mesh.string(), "-o", c.in_dir("check.json")}, {c.mesh}, {c.in_dir("check.json")}};
  append(s.arguments, c.unit_arguments());
  CheckStageOptions o;
  o.mesh = c.mesh.string();
  o.unit = c.unit;
  o.size_mm = c.size_mm;
  o.json = c.in_dir("check.json");
  o.report = c.progress.report();
  o.defects = c.progress.log();
  s.run = [o] { return run_check_stage(o).check.valid() ? kExitOk : kExitInvalidMesh; };
  return s;
}

PlanStage patchgen_stage(const PlanContext& c) {
  PlanStage s{"patchgen",
              {c.mesh.string(), "-o", c.in_dir("patches.ply"), "--png", c.in_dir("patches.png")},
              {c.mesh},
              {c.in_dir("patches.ply"), c.in_dir("patches.png")}};
  append(s.arguments, c.unit_arguments());
  if (c.options.patches > 0) append(s.arguments, {"--patches", std::to_string(c.options.patches)});
  PatchgenStageOptions o;
  o.mesh = c.mesh;
  o.output = c.in_dir("patches.ply");
  o.png = c.in_dir("patches.png");
  o.unit = c.unit;
  o.size_mm = c.size_mm;
  o.patchgen.patches = c.options.patches;
  o.report = c.progress.report();
  s.run = exit_ok_after(run_patchgen_stage, o);
  return s;
}

PlanStage unfold_stage(const PlanContext& c) {
  PlanStage s{"unfold",
              {c.in_dir("patches.ply"), "-o", c.in_dir("cut_layout.json"), "--mesh",
               c.mesh.string(), "--scale-to-mm", every_digit(c.scale_to_mm), "--png",
               c.in_dir("cut_layout.png"), "--stretch-png", c.in_dir("stretch.png")},
              {c.in_dir("patches.ply")},
              {c.in_dir("cut_layout.json"), c.in_dir("cut_layout_history.csv"),
               c.in_dir("cut_layout_history.png")}};
  UnfoldStageOptions o;
  record_if_set(s.arguments, "--max-stretch", c.options.max_stretch, o.unfold.max_stretch);
  if (c.options.smooth_cuts) s.arguments.push_back("--smooth-cuts");
  o.smooth_cuts = c.options.smooth_cuts;
  if (c.options.threads != 0)
    s.untracked_arguments = {"--threads", std::to_string(c.options.threads)};
  o.patches = c.in_dir("patches.ply");
  o.output = c.in_dir("cut_layout.json");
  o.mesh_file = c.mesh.string();
  o.scale_to_mm = c.scale_to_mm;
  o.layout_png = c.in_dir("cut_layout.png");
  o.stretch_png = c.in_dir("stretch.png");
  o.unfold.max_stretch = c.options.max_stretch;
  o.unfold.threads = c.options.threads;
  PlanProgress& progress = c.progress;
  o.unfold.on_progress = [&progress](const UnfoldProgress& p) { progress.unfold_progress(p); };
  o.on_finished = [&progress] { progress.unfold_finished(); };
  o.on_warning = [&progress](const std::string& w) { progress.warning("unfold", w); };
  o.log = progress.log();
  o.report = progress.report();
  s.run = [o] { return run_unfold_stage(o).layout.feasible ? kExitOk : kExitNotRemovable; };
  return s;
}

PlanStage moldgen_stage(const PlanContext& c) {
  PlanStage s{"moldgen",
              {c.in_dir("cut_layout.json"), c.mesh.string(), "-o", c.in_dir("flexmold.stl")},
              {c.in_dir("cut_layout.json"), c.mesh},
              {c.in_dir("flexmold.stl"), c.in_dir("flexmold.json")}};
  MoldgenStageOptions o;
  const MoldOptions defaults;
  record_if_set(s.arguments, "--thickness-mm", c.options.shell_thickness_mm,
                defaults.shell_thickness_mm);
  record_if_set(s.arguments, "--voxel-mm", c.options.voxel_mm, defaults.voxel_mm);
  record_if_set(s.arguments, "--gap-mm", c.options.cut_gap_mm, defaults.cut_gap_mm);
  record_if_set(s.arguments, "--mesh-error-mm", c.options.mesh_error_mm, defaults.mesh_error_mm);
  record_if_set(s.arguments, "--mesh-tolerance-mm", c.options.mesh_tolerance_mm,
                defaults.mesh_tolerance_mm);
  o.layout = c.in_dir("cut_layout.json");
  o.mesh = c.mesh;
  o.output = c.in_dir("flexmold.stl");
  o.mold.shell_thickness_mm = c.options.shell_thickness_mm;
  o.mold.voxel_mm = c.options.voxel_mm;
  o.mold.cut_gap_mm = c.options.cut_gap_mm;
  o.mold.mesh_error_mm = c.options.mesh_error_mm;
  o.mold.mesh_tolerance_mm = c.options.mesh_tolerance_mm;
  o.report = c.progress.report();
  s.run = exit_ok_after(run_moldgen_stage, o);
  return s;
}

PlanStage supportgen_stage(const PlanContext& c) {
  PlanStage s{"supportgen",
              {c.in_dir("flexmold.stl"), "-o", c.in_dir("support.stl"), "--gcode",
               c.in_dir("support.gcode"), "--name", c.mesh.stem().string()},
              {c.in_dir("flexmold.stl"), c.in_dir("flexmold.json")},
              {c.in_dir("support.stl"), c.in_dir("support.gcode")}};
  SupportgenStageOptions o;
  o.mold = c.in_dir("flexmold.stl");
  o.output = c.in_dir("support.stl");
  o.gcode = c.in_dir("support.gcode");
  o.label = c.mesh.stem().string();
  o.report = c.progress.report();
  s.run = exit_ok_after(run_supportgen_stage, o);
  return s;
}

PlanStage recipe_stage(const PlanContext& c) {
  PlanStage s{"recipe",
              {c.in_dir("flexmold.json"), "-o", c.in_dir("recipe.json")},
              {c.in_dir("flexmold.json")},
              {c.in_dir("recipe.json")}};
  RecipeStageOptions o;
  if (c.options.resin != o.recipe.resin) append(s.arguments, {"--resin", c.options.resin});
  o.summary = c.in_dir("flexmold.json");
  o.output = c.in_dir("recipe.json");
  o.recipe.resin = c.options.resin;
  o.report = c.progress.report();
  s.run = exit_ok_after(run_recipe_stage, o);
  return s;
}

// The stages of the plan in order; with `repairing`, a repair stage comes first and every later
// stage reads the repaired mesh.
std::vector<PlanStage> plan_stages(PlanContext& c, bool repairing) {
  std::vector<PlanStage> stages;
  if (repairing) stages.push_back(repair_stage(c));
  stages.push_back(check_stage(c));
  stages.push_back(patchgen_stage(c));
  stages.push_back(unfold_stage(c));
  stages.push_back(moldgen_stage(c));
  stages.push_back(supportgen_stage(c));
  stages.push_back(recipe_stage(c));
  return stages;
}

std::string seconds_since(const char* format, std::chrono::steady_clock::time_point t0) {
  char text[64];
  std::snprintf(text, sizeof text, format,
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  return text;
}

// Runs the stages that are not up to date, stamping each; stops at the first that fails.
void run_plan_stages(const std::vector<PlanStage>& stages, const PlanContext& c, PlanResult& r) {
  const std::size_t total = stages.size() + 1;
  for (std::size_t i = 0; i < stages.size(); ++i) {
    const PlanStage& stage = stages[i];
    const std::string fingerprint = stage_fingerprint(stage);
    if (!c.options.force && stage_is_current(stage, c.dir, fingerprint)) {
      c.progress.stage(i + 1, total, stage.name, "up to date (inputs unchanged)");
      ++r.stages_skipped;
      continue;
    }
    std::filesystem::remove(c.dir / ".stamps" / stage.name);
    c.progress.stage(i, total, stage.name, "running");
    const auto t0 = std::chrono::steady_clock::now();
    if (std::FILE* out = c.progress.report()) std::fflush(out);
    const int code = stage.run();
    if (std::FILE* out = c.progress.report()) std::fflush(out);
    ++r.stages_run;
    if (code != kExitOk) {
      r.exit_code = code;
      r.failed_stage = stage.name;
      return;
    }
    stamp_stage(stage, c.dir, fingerprint);
    c.progress.stage(i + 1, total, stage.name, seconds_since("done in %.1f s", t0));
  }
}

// The plan's numbers, from the files its stages left (run now or earlier).
void read_plan_numbers(PlanResult& r) {
  const CutLayout layout = read_cut_layout(r.dir / "cut_layout.json");
  r.pieces = layout.pieces;
  r.max_stretch = layout.verified ? layout.verified_max_stretch : layout.max_stretch;
  r.feasible = layout.feasible;
  std::ifstream in(r.dir / "recipe.json");
  const nlohmann::json recipe = nlohmann::json::parse(in);
  r.cast_volume_ml = recipe.at("cavity_volume_ml").get<double>() +
                     recipe.at("pour_channel_volume_ml").get<double>() +
                     recipe.at("vent_volume_ml").get<double>();
  r.pour_volume_ml = recipe.at("pour_volume_ml").get<double>();
}

}  // namespace

PlanResult plan(const PlanOptions& options, PlanProgress& progress) {
  PlanContext c{options, progress};
  // Paths are made absolute and normal once, so the stamps do not depend on how they were typed.
  c.mesh = std::filesystem::weakly_canonical(std::filesystem::absolute(options.mesh));
  c.dir = std::filesystem::weakly_canonical(std::filesystem::absolute(options.dir));
  // The unit decision is made once here and passed to every stage that reads the mesh. The mesh
  // is read before the job folder is made, so a missing input leaves nothing behind.
  ReadMeshResult read = read_mesh(c.mesh);
  progress.mesh_read(read.mesh);
  prepare_job_folder(c.dir, options.force);
  const UnitConversion conversion =
      convert_to_mm_in_place(read.mesh, options.unit, options.size_mm, read.declared_units);
  c.unit = conversion.unit;
  c.size_mm = options.size_mm;
  c.scale_to_mm = conversion.scale_to_mm;

  PlanResult r;
  r.dir = c.dir;
  r.repaired = options.repair && !run_mesh_check(read.mesh).valid();
  const std::vector<PlanStage> stages = plan_stages(c, r.repaired);
  r.mesh = c.mesh;
  const auto start = std::chrono::steady_clock::now();
  run_plan_stages(stages, c, r);
  if (r.exit_code != kExitOk) return r;
  if (r.repaired) read.mesh = read_mesh(c.mesh).mesh;  // the repaired mesh, already in mm
  write_plan_report(c.dir, read.mesh, c.mesh.string());
  const std::size_t total = stages.size() + 1;
  progress.stage(total, total, "report", seconds_since("wrote report.html (%.1f s in all)", start));
  read_plan_numbers(r);
  return r;
}

}  // namespace flexcast
