#include "planner/unfolder/unfold_command.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "planner/cli/command_line.h"
#include "planner/cli/option_flags.h"
#include "planner/cli/report_stream.h"
#include "planner/errors.h"
#include "planner/io/cut_layout.h"
#include "planner/patchgen/patch_ply.h"
#include "planner/render/ray_cast_renderer.h"
#include "planner/text_format.h"
#include "planner/unfolder/cut_smoothing.h"
#include "planner/unfolder/feasibility_gate.h"
#include "planner/unfolder/history_plot.h"

namespace flexcast {
namespace {

std::filesystem::path beside(const std::filesystem::path& output, const std::string& suffix) {
  return output.parent_path() / (output.stem().string() + suffix);
}

// The stage's own options, checked; the Unfolder checks its own (max_stretch).
void validate(const UnfoldStageOptions& o) {
  if (!(o.unfold.max_stretch > 1.0))
    throw InvalidOption("max_stretch", "must exceed 1 (1 = no stretch)");
  if (o.unfold.threads < 0) throw InvalidOption("threads", "must be >= 0 (0: all cores)");
  if (o.extraction.target_edge_mm < 0)
    throw InvalidOption("target_edge_mm", "must be >= 0 (0: simulate on the mesh as it is)");
  if (o.extraction.max_steps < 1) throw InvalidOption("max_steps", "must be >= 1");
  if (o.extraction.iterations_per_step < 1)
    throw InvalidOption("iterations_per_step", "must be >= 1");
  if (!(o.retry.sim_edge_mm >= 0))
    throw InvalidOption("sim_edge_mm", "must be >= 0 (0: simulate the full mesh)");
  if (!(o.verify_edge_mm >= 0))
    throw InvalidOption("verify_edge_mm",
                        "must be >= 0 (0: no verification on another discretisation)");
  if (!(o.scale_to_mm > 0)) throw InvalidOption("scale_to_mm", "must be positive");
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
  layout.extraction_start.assign(r.pieces, extraction_start_name(0));
  for (std::size_t f = 0; f < r.face_start.size() && f < r.piece_of_face.size(); ++f)
    layout.extraction_start[static_cast<std::size_t>(r.piece_of_face[f])] =
        extraction_start_name(r.face_start[f]);
  layout.piece_max_stretch = r.piece_max_stretch;
  layout.tortuosity = cut_tortuosity(layout.cuts);
  return layout;
}

// Verifies the optimised layout on an isotropic remesh (layout_verification.h) when it is within
// the limit as optimised (a piece over it already fails the gate) and asked to; `r` becomes the
// verified layout, with any cuts restored.
VerificationResult verify_layout(const PatchPly& patches, const CutGraph& graph, UnfoldResult& r,
                                 const UnfoldStageOptions& o, const BorderProjection& cut_curves) {
  VerificationResult v;
  const bool within = std::all_of(r.piece_max_stretch.begin(), r.piece_max_stretch.end(),
                                  [&](double s) { return s <= o.unfold.max_stretch; });
  if (!(o.verify_edge_mm > 0) || !within) return v;
  if (o.log)
    std::fprintf(o.log, "unfold: verifying %zu %s on a %.3g mm remesh of the cast\n", r.pieces,
                 r.pieces == 1 ? "piece" : "pieces", o.verify_edge_mm);
  VerificationOptions vo;
  vo.edge_mm = o.verify_edge_mm;
  vo.max_stretch = o.unfold.max_stretch;
  vo.threads = o.unfold.threads;
  vo.retry = o.retry;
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

// The history of the optimisation and, when asked, pictures of the layout and its stretch.
void write_history_and_pictures(const UnfoldStageOptions& o, const PatchPly& patches,
                                const CutGraph& graph, UnfoldStageResult& out) {
  const UnfoldResult& r = out.run.result;
  const double max_stretch = o.unfold.max_stretch;
  out.history_csv = o.history_csv.empty() ? beside(o.output, "_history.csv") : o.history_csv;
  out.history_plot = o.history_plot.empty() ? beside(o.output, "_history.png") : o.history_plot;
  write_history_csv(r.history, out.history_csv);
  write_history_plot(r.history, max_stretch, out.history_plot);
  if (!o.layout_png.empty()) {
    // The cut layout as in the seed's Figure 20: faces along the kept cuts in green.
    std::vector<Rgb> colours(patches.mesh.triangles.size(), Rgb{200, 200, 200});
    for (std::uint32_t k : r.kept_polylines)
      for (const auto& faces : graph.polylines[k].edge_faces)
        for (std::uint32_t f : faces) colours[f] = Rgb{30, 180, 60};
    write_png(render_face_colours(patches.mesh, colours), o.layout_png);
  }
  if (!o.stretch_png.empty())
    write_png(
        render_face_colours(patches.mesh, stretch_face_colours(r.face_max_stretch, max_stretch)),
        o.stretch_png);
}

// The result for people, on `out`.
void print_result(std::FILE* out, const std::filesystem::path& input,
                  const UnfoldStageResult& stage) {
  const UnfoldResult& r = stage.run.result;
  const ResolutionRun& run = stage.run;
  const CutLayout& layout = stage.layout;
  say(out,
      "%s: %zu patches, %zu candidate cuts (%.1f mm) -> %zu pieces, %zu cuts (%.1f mm, %.1f %%), "
      "max stretch %.4f (limit %.3f); %zu evaluations (%zu stale, %zu aborted early), %.1f s\n",
      input.string().c_str(), layout.initial_patches, stage.candidate_cuts, r.initial_cut_length_mm,
      r.pieces, r.kept_polylines.size(), r.total_cut_length_mm,
      100.0 * r.total_cut_length_mm / std::max(1e-9, r.initial_cut_length_mm), r.max_stretch,
      layout.max_stretch_limit, r.evaluations, r.stale_evaluations, r.aborted_evaluations,
      stage.seconds);
  if (r.gentle_evaluations > 0)
    say(out,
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
    say(out,
        "simulated the mold on a copy decimated to %.3g mm edges, %zu faces (the layout has "
        "%zu)%s\n",
        run.edge_mm, run.simulated_faces, stage.layout_faces, merged.c_str());
  if (layout.verified)
    say(out,
        "verified on a %.3g mm remesh (a fresh cast, each piece with its pull): max stretch %.4f "
        "(optimised %.4f), %zu cuts restored; cut tortuosity %.3f\n",
        layout.verified_edge_mm, layout.verified_max_stretch, layout.max_stretch,
        layout.restored_cuts, layout.tortuosity);
}

// Why the layout with the smooth cuts was not kept: the remesh could not be made, or a piece
// stayed over `limit` with every removal inside it undone.
std::string why_smooth_cuts_failed(const VerificationResult& v, double limit) {
  if (!v.verified) {
    for (const std::string& note : v.notes)
      if (note.rfind("could not verify", 0) == 0) return note;
    return "not verified";
  }
  return "max stretch " + format_number(v.max_stretch) + " over the limit " + format_number(limit) +
         " with " + std::to_string(v.restored_cuts) + " cuts restored";
}

}  // namespace

ExtractionOptions unfold_extraction_options() {
  ExtractionOptions o;
  o.iterations_per_step = 20;
  o.extremity_starts = RetryPolicy{}.extremity_starts;
  o.stop_at_rest = true;
  return o;
}

UnfoldStageResult run_unfold_stage(const UnfoldStageOptions& o) {
  validate(o);
  const PatchPly patches = read_patch_ply(o.patches);
  const CutGraph graph = build_cut_graph(patches.mesh, patches.patch_of_face);
  UnfoldStageResult out;
  out.candidate_cuts = graph.polylines.size();
  out.layout_faces = patches.mesh.triangles.size();
  const auto start = std::chrono::steady_clock::now();
  // The mold is simulated on a copy of the layout decimated to retry.sim_edge_mm, or finer if that
  // result is over the limit (simulation_resolution.h); the cast keeps every face of the scan, so
  // its undercuts are the real ones.
  const ExtractionCast cast(patches.mesh);
  out.run = unfold_at_coarsest_resolution(patches.mesh, patches.patch_of_face, graph, cast,
                                          o.extraction, o.unfold, o.retry);
  UnfoldResult& r = out.run.result;
  r.warnings.insert(r.warnings.begin(), out.run.notes.begin(), out.run.notes.end());
  // With --smooth-cuts, the smooth curves only when the layout with them verifies within the
  // limit; otherwise (or not asked) the mesh-edge cuts it was optimised on, verified as they are:
  // smoothing must not make a piece fail.
  CutSmoothing smoothing;
  VerificationResult verification;
  bool smooth = false;
  std::string smooth_note;
  if (o.smooth_cuts) {
    const UnfoldResult optimised = r;
    smoothing = smooth_cut_curves(patches.mesh, patches.patch_of_face, graph);
    verification = verify_layout(patches, graph, r, o, border_projection(smoothing));
    smooth = verification.verified && verification.max_stretch <= o.unfold.max_stretch;
    if (!smooth) {
      if (verification.evaluations > 0 || !verification.notes.empty())
        smooth_note = "the smooth cuts did not verify (" +
                      why_smooth_cuts_failed(verification, o.unfold.max_stretch) +
                      "): the cuts are the mesh's edges";
      r = optimised;
    }
  }
  if (!smooth) {
    verification = verify_layout(patches, graph, r, o, {});
    if (!smooth_note.empty()) verification.notes.push_back(smooth_note);
  }
  r.warnings.insert(r.warnings.end(), verification.notes.begin(), verification.notes.end());
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  const std::string mesh_file = o.mesh_file.empty() ? o.patches.string() : o.mesh_file;
  out.layout = make_cut_layout(mesh_file, o.scale_to_mm, patches, graph, r, o.unfold.max_stretch);
  if (smooth) use_smooth_cuts(patches.mesh, smoothing, r.kept_polylines, out.layout);
  record_verification(out.layout, verification, o.verify_edge_mm);
  mark_feasibility(out.layout, out.run.edge_mm, verification, o.verify_edge_mm);
  if (o.on_finished) o.on_finished();
  write_cut_layout(out.layout, o.output);
  write_history_and_pictures(o, patches, graph, out);
  if (o.on_warning)
    for (const std::string& w : r.warnings) o.on_warning(w);
  print_result(o.report, o.patches, out);
  say(o.report, "wrote %s, %s, %s\n", o.output.string().c_str(), out.history_csv.string().c_str(),
      out.history_plot.string().c_str());
  return out;
}

}  // namespace flexcast

namespace flexcast::cli {
namespace {

/// The unfold command's line before it becomes UnfoldStageOptions.
struct UnfoldLine {
  bool json = false, quiet = false, no_gentle_pull = false;
};

void add_unfold_files(CLI::App& app, UnfoldLine& l, UnfoldStageOptions& o) {
  add_input(app, "PATCHES", o.patches, "PatchGen's patches.ply (mm)");
  add_output(app, o.output, "cut_layout.json", "the cut layout to write");
  app.add_option("--mesh", o.mesh_file, "the mesh the layout names for MoldGen (default: PATCHES)")
      ->type_name("MESH");
  app.add_option("--history", o.history_csv, "the record of the run (default: OUTPUT_history.csv)")
      ->type_name("FILE.csv");
  app.add_option("--plot", o.history_plot, "its plot (default: OUTPUT_history.png)")
      ->type_name("FILE.png");
  app.add_option("--png", o.layout_png, "a picture of the kept cuts")->type_name("layout.png");
  app.add_option("--stretch-png", o.stretch_png, "a picture of each face's stretch")
      ->type_name("stretch.png");
  app.add_flag("--json", l.json, "the result as JSON on stdout, for programs (implies --quiet)");
  app.add_flag("--quiet", l.quiet, "no progress bar");
  app.add_flag("--no-gentle-pull", l.no_gentle_pull,
               "never retry a failing piece with a gentler pull");
  app.add_flag("--smooth-cuts", o.smooth_cuts,
               "try the cuts as smooth curves, kept when they verify (MoldGen may not yet open "
               "them everywhere)");
}

void add_unfold_numbers(CLI::App& app, UnfoldStageOptions& o) {
  add_number(app, "--max-stretch", o.unfold.max_stretch, "S",
             "every piece must come off within this principal stretch (TPU 92A)");
  add_whole_number(app, "--threads", o.unfold.threads, "N", "simulation threads (0: all cores)", 0,
                   " (0: all cores)");
  add_number(app, "--edge-mm", o.extraction.target_edge_mm, "MM",
             "remesh each piece to this edge, mm (0: keep the copy's triangles)");
  add_whole_number(app, "--max-steps", o.extraction.max_steps, "N",
                   "extraction steps before giving up", 1);
  add_whole_number(app, "--pd-iterations", o.extraction.iterations_per_step, "N",
                   "projective-dynamics iterations per step", 1);
  add_number(app, "--sim-edge-mm", o.retry.sim_edge_mm, "MM", "edge of the simulated copy, mm");
  add_number(app, "--verify-edge-mm", o.verify_edge_mm, "MM",
             "edge of the verification remesh, mm (0: no verification)");
  add_number(app, "--scale-to-mm", o.scale_to_mm, "K", "the mesh file's units to mm, for MoldGen");
}

// The result for programs (--json).
nlohmann::json result_json(const UnfoldStageResult& stage) {
  const UnfoldResult& r = stage.run.result;
  const ResolutionRun& run = stage.run;
  const CutLayout& layout = stage.layout;
  return {{"initial_patches", layout.initial_patches},
          {"initial_cuts", stage.candidate_cuts},
          {"pieces", r.pieces},
          {"cuts", r.kept_polylines.size()},
          {"initial_cut_length_mm", r.initial_cut_length_mm},
          {"total_cut_length_mm", r.total_cut_length_mm},
          {"cut_length_fraction", r.total_cut_length_mm / std::max(1e-9, r.initial_cut_length_mm)},
          {"max_stretch", r.max_stretch},
          {"max_stretch_limit", layout.max_stretch_limit},
          {"initial_max_stretch", r.initial_max_stretch},
          {"initial_feasible", r.initial_feasible},
          {"evaluations", r.evaluations},
          {"evaluations_all_copies", run.evaluations_all_copies},
          {"stale_evaluations", r.stale_evaluations},
          {"aborted_evaluations", r.aborted_evaluations},
          {"gentle_evaluations", r.gentle_evaluations},
          {"gentle_rescues", r.gentle_rescues},
          {"piece_pull", layout.piece_pull},
          {"peel_rescues", r.peel_rescues},
          {"extraction_start", layout.extraction_start},
          {"simulated_faces", run.simulated_faces},
          {"simulated_edge_mm", run.edge_mm},
          {"simulated_junction_merges", run.merged_junctions},
          {"seconds", stage.seconds},
          {"warnings", r.warnings},
          {"feasible", layout.feasible},
          {"verified", layout.verified},
          {"verified_max_stretch", layout.verified_max_stretch},
          {"verified_edge_mm", layout.verified_edge_mm},
          {"restored_cuts", layout.restored_cuts},
          {"piece_max_stretch", layout.piece_max_stretch},
          {"piece_verified_stretch", layout.piece_verified_stretch},
          {"tortuosity", layout.tortuosity}};
}

}  // namespace

UnfoldProgressBar::UnfoldProgressBar(bool quiet) : quiet_(quiet), tty_(isatty(2)) {}

void UnfoldProgressBar::update(const UnfoldProgress& p) {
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

void UnfoldProgressBar::finish() {
  if (!quiet_ && tty_ && printed_) std::fprintf(stderr, "\n");
}

int run_unfold_command(int argc, char** argv, int first) {
  const auto app =
      command_app("unfold", "The simulation-driven cut optimiser (the seed's Unfolder).");
  UnfoldLine l;
  UnfoldStageOptions options;
  add_unfold_files(*app, l, options);
  add_unfold_numbers(*app, options);
  parse_command_line(*app, argc, argv, first);
  options.retry.gentle_pull = !l.no_gentle_pull;
  const bool quiet = l.quiet || l.json;
  UnfoldProgressBar bar(quiet);
  options.unfold.on_progress = [&bar](const UnfoldProgress& p) { bar.update(p); };
  options.log = quiet ? nullptr : stderr;
  options.report = l.json ? nullptr : stdout;
  options.on_warning = [](const std::string& w) {
    std::fprintf(stderr, "flexmold unfold: warning: %s\n", with_flags("unfold", w).c_str());
  };
  options.on_finished = [&bar] { bar.finish(); };
  const UnfoldStageResult r = run_unfold_stage(options);
  if (l.json) std::cout << result_json(r).dump(2) << '\n';
  if (!r.layout.feasible) {
    std::fprintf(stderr,
                 "flexmold unfold: not removable: %s; %s is written marked \"feasible\": false for "
                 "you to look at (more patches, or a higher --max-stretch for a softer mold)\n",
                 not_removable_message(r.layout).c_str(), options.output.string().c_str());
    return kExitNotRemovable;
  }
  return kExitOk;
}

}  // namespace flexcast::cli
