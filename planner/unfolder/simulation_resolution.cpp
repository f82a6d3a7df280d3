#include "planner/unfolder/simulation_resolution.h"

#include <optional>

#include "planner/text_format.h"

namespace flexcast {
namespace {

ResolutionRun unfold_copy(const IndexedMesh& mesh_mm,
                          const std::vector<std::int32_t>& patch_of_face, const CutGraph& graph,
                          const ExtractionCast& cast, const ExtractionOptions& extraction,
                          const UnfoldOptions& options, const SimulationProxy* proxy,
                          double edge_mm, const RetryPolicy& retry) {
  ResolutionRun run;
  run.edge_mm = edge_mm;
  const IndexedMesh& simulated = proxy ? proxy->mesh : mesh_mm;
  run.simulated_faces = simulated.triangles.size();
  run.merged_junctions = proxy ? proxy->merged_junctions : 0;
  const PieceEvaluator evaluate = simulation_evaluator(cast, simulated, extraction);
  UnfoldOptions o = options;
  if (retry.gentle_pull)
    o.gentle_evaluate = simulation_evaluator(cast, simulated, gentle_pull(extraction, retry));
  run.result = proxy ? lift_to_full_layout(*proxy, graph,
                                           run_unfolder(proxy->mesh, proxy->patch_of_face,
                                                        proxy->graph, evaluate, o))
                     : run_unfolder(mesh_mm, patch_of_face, graph, evaluate, o);
  return run;
}

std::string describe(const ResolutionRun& run) {
  return std::to_string(run.result.pieces) + " pieces at stretch " +
         format_number(run.result.max_stretch) +
         (run.result.initial_feasible ? "" : ", from a start over the limit");
}

std::string copy_name(const SimulationProxy& proxy) {
  return proxy.merged_junctions == 0
             ? "the copy that keeps every junction"
             : "the copy with " + std::to_string(proxy.merged_junctions) +
                   (proxy.merged_junctions == 1 ? " pair of close junctions merged"
                                                : " pairs of close junctions merged");
}

// A result in several pieces on one copy at `edge` mm is unfolded once more on the other copy (with
// or without close junctions merged); the one with fewer pieces within the limit is kept (the
// first on a tie).
ResolutionRun fewer_pieces_of_both(ResolutionRun first, const SimulationProxy& first_copy,
                                   const SimulationProxy& other, const IndexedMesh& mesh_mm,
                                   const std::vector<std::int32_t>& patch_of_face,
                                   const CutGraph& graph, const ExtractionCast& cast,
                                   const ExtractionOptions& extraction,
                                   const UnfoldOptions& options, double edge,
                                   const RetryPolicy& retry, std::vector<std::string>& notes,
                                   std::size_t& evaluations) {
  ResolutionRun second =
      unfold_copy(mesh_mm, patch_of_face, graph, cast, extraction, options, &other, edge, retry);
  evaluations += second.result.evaluations;
  const bool better = second.result.max_stretch <= options.max_stretch &&
                      second.result.pieces < first.result.pieces;
  notes.push_back("simulated at " + format_number(edge) + " mm edges, " + copy_name(first_copy) +
                  " ends in " + std::to_string(first.result.pieces) + " pieces; " +
                  copy_name(other) + " in " + describe(second) +
                  (better ? ", kept" : ", not kept"));
  return better ? std::move(second) : std::move(first);
}

}  // namespace

ResolutionRun unfold_at_coarsest_resolution(const IndexedMesh& mesh_mm,
                                            const std::vector<std::int32_t>& patch_of_face,
                                            const CutGraph& graph, const ExtractionCast& cast,
                                            const ExtractionOptions& extraction,
                                            const UnfoldOptions& options,
                                            const RetryPolicy& retry) {
  const double edge_mm = retry.sim_edge_mm;
  std::vector<std::string> notes;
  std::size_t evaluations = 0;
  std::optional<ResolutionRun> best;
  auto feasible = [&](const ResolutionRun& run) {
    return run.result.max_stretch <= options.max_stretch;
  };
  auto consider = [&](ResolutionRun run) {
    if (!best || run.result.max_stretch < best->result.max_stretch) best = std::move(run);
  };
  if (edge_mm > 0) {
    for (const double edge : {edge_mm, edge_mm / 2}) {
      std::string why_not;
      const std::optional<SimulationProxy> plain =
          make_simulation_proxy(mesh_mm, patch_of_face, graph, 0, why_not, edge);
      if (!plain) {
        notes.push_back("could not decimate the layout to " + format_number(edge) + " mm edges (" +
                        why_not + ")");
        continue;
      }
      std::optional<SimulationProxy> merged =
          make_simulation_proxy(mesh_mm, patch_of_face, graph, 0, why_not, edge, true);
      if (merged && merged->merged_junctions == 0) merged.reset();  // the same copy
      // Junctions closer than an eighth of the edge leave triangles an order finer than the
      // simulated scale: that layout is simulated with them merged first.
      const bool merged_first = merged && merged->closest_merged_junctions_mm < edge / 8;
      const SimulationProxy& first = merged_first ? *merged : *plain;
      ResolutionRun run = unfold_copy(mesh_mm, patch_of_face, graph, cast, extraction, options,
                                      &first, edge, retry);
      evaluations += run.result.evaluations;
      if (feasible(run)) {
        if (run.result.pieces > 1 && merged)
          run = fewer_pieces_of_both(std::move(run), first, merged_first ? *plain : *merged,
                                     mesh_mm, patch_of_face, graph, cast, extraction, options, edge,
                                     retry, notes, evaluations);
        run.notes = std::move(notes);
        run.evaluations_all_copies = evaluations;
        return run;
      }
      notes.push_back("simulated at " + format_number(edge) +
                      " mm edges the layout ends over the limit (" + describe(run) +
                      "); trying a finer copy");
      consider(std::move(run));
    }
  }
  ResolutionRun full =
      unfold_copy(mesh_mm, patch_of_face, graph, cast, extraction, options, nullptr, 0, retry);
  evaluations += full.result.evaluations;
  if (!best || feasible(full)) {
    full.notes = std::move(notes);
    full.evaluations_all_copies = evaluations;
    return full;
  }
  notes.push_back("on the full layout too (" + describe(full) + "); keeping the lowest stretch");
  consider(std::move(full));
  best->notes = std::move(notes);
  best->evaluations_all_copies = evaluations;
  return std::move(*best);
}

}  // namespace flexcast
