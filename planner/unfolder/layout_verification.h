#pragma once
// A layout is verified on a discretisation it was not optimised on (issue 17). The Unfolder
// judges every merge on one decimated copy and keeps the best of several copies and pulls; the
// stretch of one evaluation is a maximum over every triangle and step, so that choice is biased
// towards the lucky run. The final layout is therefore simulated once more on an isotropic
// remesh of the cast (extraction/labelled_remesh.h) with its cuts embedded, on a freshly built
// cast with a finer distance grid, every piece with the pull it was recorded with.
//
//   remesh the patches at E mm ─► match its borders to the layout's polylines
//        │
//        ▼
//   simulate every piece ─► all within the limit? ── yes ─► verified
//        │ no
//        ▼
//   a failing piece: undo its most recent removal (the cut comes back; a merge splits it in two)
//        └─► simulate the new pieces ─► … until every piece verifies or a failing one is an
//            initial patch with nothing left to undo (then the layout is not removable)
//
// Undoing in reverse order returns a piece exactly to a state the Unfolder had, so the restored
// pieces carry the stretch and pull the Unfolder recorded for them.

#include <string>
#include <vector>

#include "planner/extraction/labelled_remesh.h"
#include "planner/unfolder/cut_graph.h"
#include "planner/unfolder/unfolder.h"

namespace flexcast {

/// Options of verify_on_remesh.
struct VerificationOptions {
  double edge_mm = 2.0;      ///< edge length of the isotropic remesh, mm
  double max_stretch = 1.5;  ///< the limit every piece must come off within
  int threads = 0;           ///< simulation threads; 0 = all cores
  bool restore_cuts = true;  ///< undo the last removals of a failing piece until it verifies
  RetryPolicy retry;         ///< its gentle_pull: a piece the standard pull does not free gets it
  int cast_grid_cells = 64;  ///< the fresh cast's distance grid (the optimisation uses 48)

  /// Smooth cut curves the remesh's patch borders follow (cut_smoothing.h; empty: the staircases).
  BorderProjection cut_curves;
};

/// The verified (possibly restored) layout and its numbers.
struct VerificationResult {
  bool verified = false;  ///< every piece was simulated on the remesh
  UnfoldResult layout;    ///< the layout after restored cuts (pieces, cuts, pulls, stretches)
  std::vector<double>
      piece_stretch;               ///< verified stretch of every piece of `layout` (+inf: stays on)
  double max_stretch = 0;          ///< worst of them
  std::size_t restored_cuts = 0;   ///< removals undone
  std::size_t remesh_faces = 0;    ///< faces of the remesh
  std::size_t evaluations = 0;     ///< simulations run
  std::vector<std::string> notes;  ///< what was restored, or why verification could not run
};

/// Verifies `optimised`, an Unfolder result for (`mesh_mm`, `patch_of_face`, `graph`), on an
/// isotropic remesh at `options.edge_mm`, simulating with `extraction` (and
/// gentle_pull(`extraction`, `options.retry`)).
VerificationResult verify_on_remesh(const IndexedMesh& mesh_mm,
                                    const std::vector<std::int32_t>& patch_of_face,
                                    const CutGraph& graph, const UnfoldResult& optimised,
                                    const ExtractionOptions& extraction,
                                    const VerificationOptions& options = {});

}  // namespace flexcast
