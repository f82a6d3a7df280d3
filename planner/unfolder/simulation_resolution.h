#pragma once
// Which copy of the layout the Unfolder simulates: retries 1–3 of retry_policy.h. The mold is
// simulated on the layout decimated to a set edge length (simulation_proxy.h). The greedy loop
// returns a feasible layout when its start is feasible (seed 2.2.2); PatchGen checks that on the
// full mesh, and a decimated copy changes the triangles: on a scan that is already coarse (the
// 1,000-face knight) a few patches then stretch past the limit and, if no merge absorbs them, the
// result is over the limit. So the resolutions are tried from coarse to fine and the first feasible
// result is kept. Which merges succeed also depends on the copy (a stretch maximum over every
// triangle and step is noisy), so a feasible result stuck in several pieces gets one more try on
// the other copy at that length: the one where junctions closer than the edge length merge
// (mesh/labelled_decimation.h), or the one that keeps every junction. The merged copy goes first
// when two junctions are closer than an eighth of the edge length.
//
//   unfold the copy at E mm ── within the limit? ── yes, one piece ─────────────► keep it
//        │ no                                     └─ yes, several pieces ─► unfold the other
//        │                                           E mm copy; keep the one with fewer pieces
//   unfold the copy at E/2 mm ── within the limit? ── yes ─► keep it (the same two copies)
//        │ no
//   unfold the full layout ─► keep the result with the lowest stretch of the three

#include <string>
#include <vector>

#include "planner/unfolder/simulation_proxy.h"
#include "planner/unfolder/unfolder.h"

namespace flexcast {

/// The Unfolder's result on the copy that was kept, and how it was chosen.
struct ResolutionRun {
  UnfoldResult result;  ///< for the full layout (lifted from the copy)
  double edge_mm = 0;   ///< shortest edge the copy was decimated to (0: the full layout)
  std::size_t simulated_faces = 0;  ///< faces of the simulated copy
  std::vector<std::string> notes;   ///< the copies tried and why they were refused, for the user
  std::size_t evaluations_all_copies = 0;  ///< simulations run on every copy tried, kept or not
  std::size_t merged_junctions = 0;        ///< junction pairs the kept copy merged (0: all kept)
};

/// Unfolds (`mesh_mm`, `patch_of_face`, `graph`) on copies decimated to `retry.sim_edge_mm`,
/// half that and on the full layout, in that order, pulling the pieces off `cast`, and keeps the
/// first result whose pieces all come off within `options.max_stretch`; a feasible result in
/// several pieces is also tried on the other copy at its length (close junctions merged or kept).
/// `retry.sim_edge_mm` 0 unfolds the full layout only. `retry.gentle_pull` gives failed merges a
/// second try with gentle_pull(`extraction`, `retry`).
ResolutionRun unfold_at_coarsest_resolution(const IndexedMesh& mesh_mm,
                                            const std::vector<std::int32_t>& patch_of_face,
                                            const CutGraph& graph, const ExtractionCast& cast,
                                            const ExtractionOptions& extraction,
                                            const UnfoldOptions& options,
                                            const RetryPolicy& retry = {});

}  // namespace flexcast
