#pragma once
// The Unfolder (seed 2.2.1–2.2.2): start from the dense cut layout of the initial patches and
// greedily remove cut polylines while every mold piece stays removable.
//
//   evaluate every removal ─► heap keyed by max stretch
//        │
//        ▼
//   top entry ── stale or aborted ──► re-evaluate (a fixed-size batch, in parallel) ─► back in heap
//        │ fresh
//        ├── stretch > limit or not extracted ──► stop: nothing feasible is left
//        └── feasible ──► remove the polyline (merge two pieces or close a cut in one),
//                         mark entries on the merged piece's border stale, raise the abort
//                         threshold to the 30th percentile of the heap, record a history step
//
// Batches have a fixed size, so the evaluations made — and the result — do not depend on the
// number of threads.
//
// A layout is feasible when *some* extraction movement frees every piece (seed 2.2: "a feasible
// extraction sequence"); the seed's force field is one heuristic for finding it. When a merge of
// two pieces (or an initial patch) fails for good under it — over the limit or stuck at the step
// limit, not merely aborted early — the Unfolder tries a second, gentler pull (half the forces,
// twice the steps: what a technician does when the mold resists; retry_policy.h) before giving
// the merge up.
// Closing a cut inside one piece gets no second try: it only shortens the cut. Before that, a
// pull that stalls (the piece stuck on the cast at the step limit) is searched from the piece's
// free ends (ExtractionOptions::extremity_starts, retry_policy.h); the start that freed every
// final piece is recorded.

#include <array>
#include <functional>
#include <string>
#include <vector>

#include "planner/extraction/extraction_simulation.h"
#include "planner/unfolder/cut_graph.h"
#include "planner/unfolder/retry_policy.h"

namespace flexcast {

/// Outcome of simulating one candidate piece.
struct PieceEvaluation {
  ExtractionStatus status = ExtractionStatus::kInfeasible;  ///< extracted, infeasible or aborted
  double max_stretch = 1;                                   ///< worst principal stretch seen
  std::vector<double> face_max_stretch;  ///< per face of the piece, in `faces` order
  int start = 0;  ///< the pull that gave it: 0 the seed's, k >= 1 the peel from extremity k
  Eigen::Vector3d start_point_mm{0, 0, 0};  ///< where that peel started (rest position), mm
};

/// Scores the piece made of `faces`, slit open along `cuts`, aborting past `abort_stretch`.
/// Called from several threads at once.
using PieceEvaluator =
    std::function<PieceEvaluation(const std::vector<std::uint32_t>& faces,
                                  const std::vector<MeshEdge>& cuts, double abort_stretch)>;

/// The real evaluator: builds the piece on `surface_mm` and simulates its extraction from `cast`.
/// Both must outlive the evaluator.
PieceEvaluator simulation_evaluator(const ExtractionCast& cast, const IndexedMesh& surface_mm,
                                    const ExtractionOptions& options = {});

/// Where the greedy loop is, for a progress bar.
struct UnfoldProgress {
  std::size_t step = 0;              ///< cuts removed so far
  std::size_t pieces = 0;            ///< current mold pieces
  double cut_length_mm = 0;          ///< current total cut length
  double initial_cut_length_mm = 0;  ///< total length of the initial layout
  double abort_threshold = 0;        ///< current early-abort stretch
  std::size_t evaluations = 0;       ///< simulations run so far
};

/// Options of run_unfolder.
struct UnfoldOptions {
  double max_stretch = 1.5;  ///< feasibility limit on the principal stretch (TPU 92A, README)
  int threads = 0;           ///< evaluation threads; 0 = all cores
  std::size_t batch_size =
      8;  ///< heap entries re-evaluated together (fixed: results do not depend on threads)
  double abort_percentile =
      0.3;  ///< early abort at this percentile of the heap's scores (seed: 30th)
  std::function<void(const UnfoldProgress&)>
      on_progress;  ///< called after every step (may be empty)
  PieceEvaluator
      gentle_evaluate;  ///< second try for a failed merge and initial patch (empty: none)
};

/// One step of the greedy loop, for the cut-length / stretch record (the seed's Figure 15).
struct UnfoldStep {
  std::size_t step = 0;            ///< cuts removed so far (0 = the initial layout)
  double total_cut_length_mm = 0;  ///< cut length after the step
  double max_stretch = 0;          ///< worst stretch over all pieces after the step
  std::size_t pieces = 0;          ///< pieces after the step
  std::size_t evaluations = 0;     ///< simulations run up to this step
};

/// One removal of the greedy loop, with what it replaced, so that it can be undone (the
/// verification restores the cuts of a piece that fails, most recent removal first).
struct UnfoldRemoval {
  std::uint32_t polyline = 0;  ///< the polyline removed (index into the graph)
  bool merge = false;          ///< it joined two pieces (else it closed a cut in one)
  std::array<double, 2> stretch_before{
      1, 1};  ///< stretch of the piece(s) on its two sides before (+inf: stuck)
  std::array<bool, 2> gentle_before{false, false};  ///< their pulls before: the gentle one
};

/// The optimised layout and the statistics of the run.
struct UnfoldResult {
  std::vector<std::uint32_t> kept_polylines;  ///< indices into CutGraph::polylines still cut
  std::vector<std::int32_t> piece_of_face;    ///< final piece of every face (0..pieces-1)
  std::size_t pieces = 0;                     ///< final mold pieces
  double max_stretch = 0;                     ///< worst stretch over the final pieces
  std::vector<double> face_max_stretch;       ///< per face, from the final pieces' extractions
  double initial_cut_length_mm = 0;           ///< the dense layout's cut length
  double total_cut_length_mm = 0;             ///< the result's cut length
  double initial_max_stretch = 0;             ///< worst stretch of the initial patches
  bool initial_feasible = true;               ///< every initial patch extracts within the limit
  std::size_t evaluations = 0;                ///< simulations run
  std::size_t stale_evaluations = 0;          ///< re-evaluations of stale entries (mailboxing)
  std::size_t aborted_evaluations = 0;        ///< evaluations stopped by the early abort
  std::size_t gentle_evaluations = 0;  ///< second, gentle tries (counted in `evaluations` too)
  std::size_t gentle_rescues = 0;      ///< gentle tries that came off within the limit
  std::vector<bool> piece_gentle;      ///< per final piece: freed by the gentle pull
  std::vector<int> piece_start;        ///< per final piece: 0 the seed's pull, k the peel from k
  std::vector<Eigen::Vector3d> piece_start_point_mm;  ///< per final piece: where its peel began
  std::vector<int> face_start;   ///< per face: the start of its piece (survives the verification)
  std::size_t peel_rescues = 0;  ///< evaluations a peel freed within the limit (seed's pull stuck)
  std::vector<UnfoldStep> history;    ///< one record per step, starting with the initial layout
  std::vector<std::string> warnings;  ///< e.g. nothing could be removed
  std::vector<double>
      piece_max_stretch;  ///< per final piece: its stretch (+inf: it stays on the cast)
  std::vector<UnfoldRemoval> removals;  ///< the removals in the order they were made
};

/// Runs the greedy optimisation on `graph` (built from `patch_of_face` on `mesh_mm`).
UnfoldResult run_unfolder(const IndexedMesh& mesh_mm,
                          const std::vector<std::int32_t>& patch_of_face, const CutGraph& graph,
                          const PieceEvaluator& evaluate, const UnfoldOptions& options = {});

}  // namespace flexcast
