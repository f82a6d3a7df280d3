#include "planner/unfolder/unfold_command.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "planner/cli/arguments.h"
#include "planner/errors.h"
#include "planner/io/cut_layout.h"
#include "planner/patchgen/patch_ply.h"
#include "planner/render/ray_cast_renderer.h"
#include "planner/text_format.h"
#include "planner/unfolder/cut_smoothing.h"
#include "planner/unfolder/feasibility_gate.h"
#include "planner/unfolder/history_plot.h"
#include "planner/unfolder/layout_verification.h"
#include "planner/unfolder/simulation_resolution.h"
#include "planner/unfolder/unfolder.h"

namespace flexcast::cli {
namespace {

/// The shortest edge of the simulated mold, mm: the layout is decimated until no shorter edge is
/// left (simulation_proxy.h, simulation_resolution.h). About 1.6 shell thicknesses (MoldGen's
/// 2.5 mm wall): a thin shell cannot follow finer detail, and finer pieces stretch in tiny
/// features.
constexpr double kDefaultSimulationEdgeMm = 4.0;

/// Projective-dynamics iterations per step: twice PatchGen's 10. At 4 mm the pieces are small
/// enough to afford it, and a better converged step stretches less where a piece is stuck
/// (fertility and gargo reach one piece at 20, two at 10).
constexpr int kDefaultIterationsPerStep = 20;

constexpr const char* kUsage =
    "usage: flexmold unfold patches.ply -o cut_layout.json [--max-stretch S] [--threads N]\n"
    "       [--edge-mm E] [--max-steps N] [--pd-iterations N] [--sim-edge-mm L] [--mesh MESH]\n"
    "       [--scale-to-mm K] [--history FILE.csv] [--plot FILE.png] [--png layout.png]\n"
    "       [--stretch-png stretch.png] [--verify-edge-mm V] [--no-gentle-pull] [--json] [--quiet]";

/// A one-line progress bar on stderr; on a terminal it redraws in place.
// The unfold progress on stderr: redrawn in place on a terminal (at most 10 times a second), and
// one line every 5 s in a log, so `plan` shows that the minute-long stage is moving.
class ProgressBar {
 public:
  explicit ProgressBar(bool quiet) : quiet_(quiet), tty_(isatty(2)) {}
  void update(const UnfoldProgress& p) {
    if (quiet_) return;
    const auto now = std::chrono::steady_clock::now();
    if (printed_ &&
        now - last_ < (tty_ ? std::chrono::milliseconds(100) : std::chrono::milliseconds(5000)))
      return;
    printed_ = true;
    last_ = now;
    const double done =
        p.initial_cut_length_mm > 0 ? 1.0 - p.cut_length_mm / p.initial_cut_length_mm : 0;
    const int filled = static_cast<int>(std::lround(30 * std::clamp(done, 0.0, 1.0)));
    std::fprintf(stderr, "%sunfold [%.*s%*s] cut %.0f/%.0f mm, %zu %s, %zu simulations%s",
                 tty_ ? "\r" : "", filled, "==============================", 30 - filled, "",
                 p.cut_length_mm, p.initial_cut_length_mm, p.pieces,
                 p.pieces == 1 ? "piece" : "pieces", p.evaluations, tty_ ? "" : "\n");
    std::fflush(stderr);
  }
  void finish() {
    if (!quiet_ && tty_ && printed_) std::fprintf(stderr, "\n");
  }

 private:
  bool quiet_, tty_;
  bool printed_ = false;
  std::chrono::steady_clock::time_point last_;
};

std::filesystem::path beside(const std::filesystem::path& output, const std::string& suffix) {
  return output.parent_path() / (output.stem().string() + suffix);
}

// The command line's options, each checked; the defaults are the library's.
struct UnfoldCommandOptions {
  UnfoldOptions unfold;          // the Unfolder
  ExtractionOptions extraction;  // the simulation of each piece
  double sim_edge_mm = 0;        // the simulated copy's edge length, mm (0: the full mesh)
  double scale_to_mm = 1;        // file units to mm, recorded for MoldGen
  double verify_edge_mm = VerificationOptions{}.edge_mm;  // the verification remesh (0: none)
};

UnfoldCommandOptions parse_unfold_options(const Arguments& args) {
  UnfoldCommandOptions o;
  UnfoldOptions& options = o.unfold;
  options.max_stretch = args.number("--max-stretch", options.max_stretch);
  if (!(options.max_stretch > 1.0))
    throw UsageError("--max-stretch must exceed 1 (1 = no stretch)");
  const double threads = args.number("--threads", 0);
  if (threads < 0 || threads != std::floor(threads))
    throw UsageError("--threads must be a whole number >= 0 (0: all cores)");
  options.threads = static_cast<int>(threads);
  ExtractionOptions& extraction = o.extraction;
  extraction.target_edge_mm = args.number("--edge-mm", 0);
  if (extraction.target_edge_mm < 0)
    throw UsageError("--edge-mm must be >= 0 (0: simulate on the mesh as it is)");
  const double steps = args.number("--max-steps", extraction.max_steps);
  if (steps < 1 || steps != std::floor(steps))
    throw UsageError("--max-steps must be a whole number >= 1");
  extraction.max_steps = static_cast<int>(steps);
  const double iterations = args.number("--pd-iterations", kDefaultIterationsPerStep);
  if (iterations < 1 || iterations != std::floor(iterations))
    throw UsageError("--pd-iterations must be a whole number >= 1");
  extraction.iterations_per_step = static_cast<int>(iterations);
  o.sim_edge_mm = args.number("--sim-edge-mm", kDefaultSimulationEdgeMm);
  if (!(o.sim_edge_mm >= 0))
    throw UsageError("--sim-edge-mm must be >= 0 (0: simulate the full mesh)");
  o.verify_edge_mm = args.number("--verify-edge-mm", o.verify_edge_mm);
  if (!(o.verify_edge_mm >= 0))
    throw UsageError(
        "--verify-edge-mm must be >= 0 (0: no verification on another discretisation)");
  o.scale_to_mm = args.number("--scale-to-mm", 1.0);
  if (!(o.scale_to_mm > 0)) throw UsageError("--scale-to-mm must be positive");
  return o;
}

// The layout MoldGen reads: the kept cuts as polylines on the mesh, the pieces and their pulls.
CutLayout make_cut_layout(const std::string& mesh_file, double scale_to_mm, const PatchPly& patches,
                          const CutGraph& graph, const UnfoldResult& r, double max_stretch) {
  CutLayout layout;
  layout.mesh_file = mesh_file;
  layout.scale_to_mm = scale_to_mm;
  layout.mesh = mesh_fingerprint(patches.mesh);
  for (std::uint32_t k : r.kept_polylines) {
    const CutPolyline& line = graph.polylines[k];
    Cut cut;
    cut.id = static_cast<std::uint32_t>(layout.cuts.size());
    cut.patches = line.patches;
    cut.vertices = line.vertices;
    for (std::uint32_t v : line.vertices) cut.points_mm.push_back(patches.mesh.positions[v]);
    cut.length_mm = line.length_mm;
    layout.cuts.push_back(std::move(cut));
  }
  layout.total_cut_length_mm = r.total_cut_length_mm;
  layout.piece_of_face = r.piece_of_face;
  layout.pieces = r.pieces;
  std::int32_t max_patch = -1;
  for (std::int32_t p : patches.patch_of_face) max_patch = std::max(max_patch, p);
  layout.initial_patches = static_cast<std::size_t>(max_patch + 1);
  layout.max_stretch = r.max_stretch;
  layout.max_stretch_limit = max_stretch;
  layout.face_max_stretch = r.face_max_stretch;
  for (bool gentle : r.piece_gentle) layout.piece_pull.push_back(gentle ? "gentle" : "standard");
  layout.piece_max_stretch = r.piece_max_stretch;
  layout.tortuosity = cut_tortuosity(layout.cuts);
  return layout;
}

// Verifies the optimised layout on an isotropic remesh (layout_verification.h) when it is within
// the limit as optimised (a piece over it already fails the gate) and asked to; `r` becomes the
// verified layout, with any cuts restored.
VerificationResult verify_layout(const PatchPly& patches, const CutGraph& graph, UnfoldResult& r,
                                 const UnfoldCommandOptions& o, bool gentle_pull, bool quiet,
                                 const BorderProjection& cut_curves) {
  VerificationResult v;
  const bool within = std::all_of(r.piece_max_stretch.begin(), r.piece_max_stretch.end(),
                                  [&](double s) { return s <= o.unfold.max_stretch; });
  if (!(o.verify_edge_mm > 0) || !within) return v;
  if (!quiet)
    std::fprintf(stderr, "unfold: verifying %zu %s on a %.3g mm remesh of the cast\n", r.pieces,
                 r.pieces == 1 ? "piece" : "pieces", o.verify_edge_mm);
  VerificationOptions vo;
  vo.edge_mm = o.verify_edge_mm;
  vo.max_stretch = o.unfold.max_stretch;
  vo.threads = o.unfold.threads;
  vo.gentle_pull = gentle_pull;
  vo.cut_curves = cut_curves;
  v = verify_on_remesh(patches.mesh, patches.patch_of_face, graph, r, o.extraction, vo);
  r = v.layout;
  return v;
}

// The verification's numbers in the layout.
void record_verification(CutLayout& layout, const VerificationResult& v, double verify_edge_mm) {
  layout.verified = v.verified;
  layout.verified_edge_mm = v.verified ? verify_edge_mm : 0;
  layout.verified_max_stretch = v.verified ? v.max_stretch : 0;
  layout.piece_verified_stretch = v.piece_stretch;
  layout.restored_cuts = v.restored_cuts;
}

// The gate: the pieces over the limit, from the verification when it ran, else as optimised. A
// verification that was asked for and could not be made leaves the layout unproven: not feasible.
void mark_feasibility(CutLayout& layout, double sim_edge_mm, const VerificationResult& v,
                      double verify_edge_mm) {
  const std::string optimised_on =
      sim_edge_mm > 0 ? "on the " + format_number(sim_edge_mm) + " mm copy it was optimised on"
                      : "on the mesh it was optimised on";
  if (layout.verified)
    layout.infeasible_pieces = find_infeasible_pieces(
        layout.piece_verified_stretch, layout.max_stretch_limit,
        "when verified on a " + format_number(layout.verified_edge_mm) + " mm remesh");
  else
    layout.infeasible_pieces =
        find_infeasible_pieces(layout.piece_max_stretch, layout.max_stretch_limit, optimised_on);
  if (verify_edge_mm > 0 && !layout.verified && layout.infeasible_pieces.empty())
    for (std::size_t p = 0; p < layout.pieces; ++p)
      layout.infeasible_pieces.push_back(
          {p, layout.piece_max_stretch[p],
           "is unproven: " + (v.notes.empty() ? std::string("not verified") : v.notes.back())});
  layout.feasible = layout.infeasible_pieces.empty();
}

// Where the history of the optimisation went (CSV and plot).
struct HistoryFiles {
  std::filesystem::path csv, plot;  // the files written
};

// The history of the optimisation and, when asked, pictures of the layout and its stretch.
HistoryFiles write_history_and_pictures(const Arguments& args, const std::filesystem::path& output,
                                        const PatchPly& patches, const CutGraph& graph,
                                        const UnfoldResult& r, double max_stretch) {
  const std::filesystem::path history =
      args.get("--history", beside(output, "_history.csv").string());
  const std::filesystem::path plot = args.get("--plot", beside(output, "_history.png").string());
  write_history_csv(r.history, history);
  write_history_plot(r.history, max_stretch, plot);
  if (const std::string png = args.get("--png", ""); !png.empty()) {
    // The cut layout as in the seed's Figure 20: faces along the kept cuts in green.
    std::vector<Rgb> colours(patches.mesh.triangles.size(), Rgb{200, 200, 200});
    for (std::uint32_t k : r.kept_polylines)
      for (const auto& faces : graph.polylines[k].edge_faces)
        for (std::uint32_t f : faces) colours[f] = Rgb{30, 180, 60};
    write_png(render_face_colours(patches.mesh, colours), png);
  }
  if (const std::string png = args.get("--stretch-png", ""); !png.empty())
    write_png(
        render_face_colours(patches.mesh, stretch_face_colours(r.face_max_stretch, max_stretch)),
        png);
  return {history, plot};
}

// The result on stdout: JSON with --json, else a few lines for people.
void print_result(const Arguments& args, const std::filesystem::path& input,
                  const std::filesystem::path& output, const PatchPly& patches,
                  const CutGraph& graph, const CutLayout& layout, const ResolutionRun& run,
                  double max_stretch, double seconds, const HistoryFiles& files) {
  const UnfoldResult& r = run.result;
  if (args.has("--json")) {
    std::cout << nlohmann::json{{"initial_patches", layout.initial_patches},
                                {"initial_cuts", graph.polylines.size()},
                                {"pieces", r.pieces},
                                {"cuts", r.kept_polylines.size()},
                                {"initial_cut_length_mm", r.initial_cut_length_mm},
                                {"total_cut_length_mm", r.total_cut_length_mm},
                                {"cut_length_fraction",
                                 r.total_cut_length_mm / std::max(1e-9, r.initial_cut_length_mm)},
                                {"max_stretch", r.max_stretch},
                                {"max_stretch_limit", max_stretch},
                                {"initial_max_stretch", r.initial_max_stretch},
                                {"initial_feasible", r.initial_feasible},
                                {"evaluations", r.evaluations},
                                {"evaluations_all_copies", run.evaluations_all_copies},
                                {"stale_evaluations", r.stale_evaluations},
                                {"aborted_evaluations", r.aborted_evaluations},
                                {"gentle_evaluations", r.gentle_evaluations},
                                {"gentle_rescues", r.gentle_rescues},
                                {"piece_pull", layout.piece_pull},
                                {"simulated_faces", run.simulated_faces},
                                {"simulated_edge_mm", run.edge_mm},
                                {"simulated_junction_merges", run.merged_junctions},
                                {"seconds", seconds},
                                {"warnings", r.warnings},
                                {"feasible", layout.feasible},
                                {"verified", layout.verified},
                                {"verified_max_stretch", layout.verified_max_stretch},
                                {"verified_edge_mm", layout.verified_edge_mm},
                                {"restored_cuts", layout.restored_cuts},
                                {"piece_max_stretch", layout.piece_max_stretch},
                                {"piece_verified_stretch", layout.piece_verified_stretch},
                                {"tortuosity", layout.tortuosity}}
                     .dump(2)
              << '\n';
  } else {
    std::printf(
        "%s: %zu patches, %zu candidate cuts (%.1f mm) -> %zu pieces, %zu cuts (%.1f mm, %.1f %%), "
        "max stretch %.4f (limit %.3f); %zu evaluations (%zu stale, %zu aborted early), %.1f s\n",
        input.string().c_str(), layout.initial_patches, graph.polylines.size(),
        r.initial_cut_length_mm, r.pieces, r.kept_polylines.size(), r.total_cut_length_mm,
        100.0 * r.total_cut_length_mm / std::max(1e-9, r.initial_cut_length_mm), r.max_stretch,
        max_stretch, r.evaluations, r.stale_evaluations, r.aborted_evaluations, seconds);
    if (r.gentle_evaluations > 0)
      std::printf(
          "gentle second pull: %zu tries, %zu came off within the limit; %zu of %zu pieces need "
          "it\n",
          r.gentle_evaluations, r.gentle_rescues,
          static_cast<std::size_t>(std::count(r.piece_gentle.begin(), r.piece_gentle.end(), true)),
          r.pieces);
    const std::string merged = run.merged_junctions > 0
                                   ? ", " + std::to_string(run.merged_junctions) +
                                         (run.merged_junctions == 1 ? " pair" : " pairs") +
                                         " of close junctions merged"
                                   : "";
    if (run.edge_mm > 0)
      std::printf(
          "simulated the mold on a copy decimated to %.3g mm edges, %zu faces (the layout has "
          "%zu)%s\n",
          run.edge_mm, run.simulated_faces, patches.mesh.triangles.size(), merged.c_str());
    if (layout.verified)
      std::printf(
          "verified on a %.3g mm remesh (a fresh cast, each piece with its pull): max stretch %.4f "
          "(optimised %.4f), %zu cuts restored; cut tortuosity %.3f\n",
          layout.verified_edge_mm, layout.verified_max_stretch, layout.max_stretch,
          layout.restored_cuts, layout.tortuosity);
    std::printf("wrote %s, %s, %s\n", output.string().c_str(), files.csv.string().c_str(),
                files.plot.string().c_str());
  }
}

}  // namespace

int run_unfold_command(int argc, char** argv, int first) {
  Arguments args;
  args.option("-o")
      .option("--max-stretch")
      .option("--threads")
      .option("--edge-mm")
      .option("--max-steps")
      .option("--pd-iterations")
      .option("--sim-edge-mm")
      .option("--mesh")
      .option("--scale-to-mm")
      .option("--history")
      .option("--plot")
      .option("--png")
      .option("--stretch-png")
      .option("--verify-edge-mm")
      .flag("--json")
      .flag("--quiet")
      .flag("--no-gentle-pull");
  args.parse(argc, argv, first);
  if (args.positionals().size() != 1 || args.get("-o", "").empty()) throw UsageError(kUsage);
  const std::filesystem::path input = args.positionals().front(), output = args.get("-o", "");
  UnfoldCommandOptions options = parse_unfold_options(args);

  const PatchPly patches = read_patch_ply(input);
  const CutGraph graph = build_cut_graph(patches.mesh, patches.patch_of_face);
  const auto start = std::chrono::steady_clock::now();
  // The mold is simulated on a copy of the layout decimated to --sim-edge-mm, or finer if that
  // result is over the limit (simulation_resolution.h); the cast keeps every face of the scan, so
  // its undercuts are the real ones.
  const ExtractionCast cast(patches.mesh);
  ProgressBar bar(args.has("--quiet") || args.has("--json"));
  options.unfold.on_progress = [&bar](const UnfoldProgress& p) { bar.update(p); };
  ResolutionRun run = unfold_at_coarsest_resolution(
      patches.mesh, patches.patch_of_face, graph, cast, options.extraction, options.unfold,
      options.sim_edge_mm, !args.has("--no-gentle-pull"));
  UnfoldResult& r = run.result;
  const std::vector<std::string>& notes = run.notes;
  r.warnings.insert(r.warnings.begin(), notes.begin(), notes.end());
  const CutSmoothing smoothing = smooth_cut_curves(patches.mesh, patches.patch_of_face, graph);
  const VerificationResult verification =
      verify_layout(patches, graph, r, options, !args.has("--no-gentle-pull"),
                    args.has("--quiet") || args.has("--json"), border_projection(smoothing));
  r.warnings.insert(r.warnings.end(), verification.notes.begin(), verification.notes.end());
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  bar.finish();

  CutLayout layout = make_cut_layout(args.get("--mesh", input.string()), options.scale_to_mm,
                                     patches, graph, r, options.unfold.max_stretch);
  use_smooth_cuts(patches.mesh, smoothing, r.kept_polylines, layout);  // the smooth curves
  record_verification(layout, verification, options.verify_edge_mm);
  mark_feasibility(layout, run.edge_mm, verification, options.verify_edge_mm);
  write_cut_layout(layout, output);
  const HistoryFiles files =
      write_history_and_pictures(args, output, patches, graph, r, options.unfold.max_stretch);
  for (const std::string& w : r.warnings)
    std::fprintf(stderr, "flexmold unfold: warning: %s\n", w.c_str());
  print_result(args, input, output, patches, graph, layout, run, options.unfold.max_stretch,
               seconds, files);
  if (!layout.feasible) {
    std::fprintf(stderr,
                 "flexmold unfold: not removable: %s; %s is written marked \"feasible\": false for "
                 "you to look at (more patches, or a higher --max-stretch for a softer mold)\n",
                 not_removable_message(layout).c_str(), output.string().c_str());
    return kExitNotRemovable;
  }
  return kExitOk;
}

}  // namespace flexcast::cli
