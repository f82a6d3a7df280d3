#pragma once
// The one owner of the unfold stage's retries: what is tried again, and in which order, when a
// simulated pull does not free a piece within the limit. The Unfolder's greedy loop (unfolder.h)
// judges merges with one pull on one copy of the layout; the retries below are the heuristics
// around it, applied by simulation_resolution.cpp (copies), unfolder.cpp (the gentle pull of a
// merge) and layout_verification.cpp (the gentle pull of a verified piece).
//
//   1. simulate on the copy decimated to sim_edge_mm ──────────── within the limit? ─► 3.
//        │ no                                                                        │
//   2. the finer copy at sim_edge_mm / 2, then the full layout ── first within it ───┤
//      (none within the limit: the lowest stretch of the three is kept)              │
//   3. several pieces: the other copy at that edge length (close junctions merged or │
//      kept); the one with fewer pieces within the limit is kept ◄───────────────────┘
//   0. every pull of the stage, in the Unfolder and the verification, in this order of starts:
//        a. the seed's pull, moving forces from the piece's cut border ── comes off, or stretches
//           past the abort? ─► its result, as the seed's (never searched)
//        b. it stalls (stuck on the cast at the step limit): peels from the piece's free ends,
//           extremities 1..extremity_starts (farthest-point samples of the geodesic distance from
//           its innermost vertex, most protruding first), on the same remesh and factorisation;
//           a peel after one that freed it aborts once it stretches more. The best is kept and
//           its start recorded (cut_layout.json `extraction_start`).
//        Every pull of the stage (seed's and peels) ends as stuck once the piece has come to rest
//        on the cast too slow to leave before the step limit (ExtractionOptions::stop_at_rest):
//        the steps a stuck pull no longer runs pay for the peels.
//   4. inside every run of 1–3 and in the verification: a merge or an initial patch that fails
//      for good under the standard pull and its peels is pulled once more, gently (gentle_pull,
//      from the border only)

#include "planner/extraction/extraction_simulation.h"

namespace flexcast {

/// The retries of the unfold stage, in the order above.
struct RetryPolicy {
  /// 1–3: shortest edge of the simulated copy, mm (0: simulate the full layout only). About 1.6
  /// shell thicknesses (MoldGen's 2.5 mm wall): a thin shell cannot follow finer detail, and
  /// finer pieces stretch in tiny features.
  double sim_edge_mm = 4.0;
  /// 4: a failed merge or initial patch, and a verified piece the standard pull does not free,
  /// get a second try with gentle_pull().
  bool gentle_pull = true;
  /// 4: the gentle pull's accelerations as a fraction of the standard ones.
  double gentle_acceleration_fraction = 0.5;
  /// 4: the gentle pull's step limit as a multiple of the standard one.
  int gentle_step_factor = 2;
  /// 0b: free ends a stalled pull is peeled from (the stage's ExtractionOptions take it from
  /// here, unfold_extraction_options()); 0: the seed's pull only. Off by default: on the
  /// figurines at 60 mm the peels freed merges on the 4 mm copy (3 on figurine-1 and on -6) that
  /// the 2 mm verification split again, for the same pieces (figurine-1 within one build: +6 %
  /// CPU, 13 cuts restored instead of 11; figurine-6 against 7f9a29c: 152 s against 21 s).
  int extremity_starts = 0;
};

/// The gentler extraction movement of retry 4: `standard` with its detaching and moving
/// accelerations scaled by `policy.gentle_acceleration_fraction` and its step limit by
/// `policy.gentle_step_factor` (half the forces, twice the steps by default: what a technician
/// does when the mold resists), from the border only (the peels ran in the standard pull).
ExtractionOptions gentle_pull(const ExtractionOptions& standard, const RetryPolicy& policy = {});

}  // namespace flexcast
