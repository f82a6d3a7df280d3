#include "unfold/simulation_resolution.h"

#include <optional>

#include "text_format.h"

namespace flexcast {
namespace {

ResolutionRun unfold_copy(const IndexedMesh& mesh_mm, const std::vector<std::int32_t>& patch_of_face, const CutGraph& graph,
                          const ExtractionCast& cast, const ExtractionOptions& extraction, const UnfoldOptions& options,
                          const std::optional<SimulationProxy>& proxy, double edge_mm, bool second_pull) {
  ResolutionRun run;
  run.edge_mm = edge_mm;
  const IndexedMesh& simulated = proxy ? proxy->mesh : mesh_mm;
  run.simulated_faces = simulated.triangles.size();
  const PieceEvaluator evaluate = simulation_evaluator(cast, simulated, extraction);
  UnfoldOptions o = options;
  if (second_pull) o.gentle_evaluate = simulation_evaluator(cast, simulated, gentle_pull(extraction));
  run.result = proxy ? lift_to_full_layout(*proxy, graph,
                                           run_unfolder(proxy->mesh, proxy->patch_of_face, proxy->graph, evaluate, o))
                     : run_unfolder(mesh_mm, patch_of_face, graph, evaluate, o);
  return run;
}

std::string describe(const ResolutionRun& run) {
  return std::to_string(run.result.pieces) + " pieces at stretch " + format_number(run.result.max_stretch) +
         (run.result.initial_feasible ? "" : ", from a start over the limit");
}

}  // namespace

ResolutionRun unfold_at_coarsest_resolution(const IndexedMesh& mesh_mm, const std::vector<std::int32_t>& patch_of_face,
                                            const CutGraph& graph, const ExtractionCast& cast,
                                            const ExtractionOptions& extraction, const UnfoldOptions& options,
                                            double edge_mm, bool second_pull) {
  std::vector<std::string> notes;
  std::size_t evaluations = 0;
  std::optional<ResolutionRun> best;
  auto feasible = [&](const ResolutionRun& run) { return run.result.max_stretch <= options.max_stretch; };
  auto consider = [&](ResolutionRun run) {
    if (!best || run.result.max_stretch < best->result.max_stretch) best = std::move(run);
  };
  if (edge_mm > 0) {
    for (const double edge : {edge_mm, edge_mm / 2}) {
      std::string why_not;
      const std::optional<SimulationProxy> proxy = make_simulation_proxy(mesh_mm, patch_of_face, graph, 0, why_not, edge);
      if (!proxy) {
        notes.push_back("could not decimate the layout to " + format_number(edge) + " mm edges (" + why_not + ")");
        continue;
      }
      ResolutionRun run = unfold_copy(mesh_mm, patch_of_face, graph, cast, extraction, options, proxy, edge, second_pull);
      evaluations += run.result.evaluations;
      if (feasible(run)) {
        run.notes = std::move(notes);
        run.evaluations_all_copies = evaluations;
        return run;
      }
      notes.push_back("simulated at " + format_number(edge) + " mm edges the layout ends over the limit (" + describe(run) +
                      "); trying a finer copy");
      consider(std::move(run));
    }
  }
  ResolutionRun full = unfold_copy(mesh_mm, patch_of_face, graph, cast, extraction, options, std::nullopt, 0, second_pull);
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
