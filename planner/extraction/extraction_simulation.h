#pragma once
// The seed's feasibility test of one mold piece (sections 2.2.4–2.2.5): the piece, a thin shell,
// starts on the cast surface and is pulled off by detaching forces (outward along the distance
// field, falling linearly to zero at a third of the bounding-box diagonal) and moving forces (a
// rigid motion fitted to pairs of points on geodesic isolines from the border, pulling the 30 %
// of vertices farthest from the border). Projective dynamics (Bouaziz et al. 2014) integrates it:
//
//   rest piece ─► remesh ─► geodesics, isoline pairs, prefactored system
//        │
//        ▼  every step
//   contact planes from the cast ─► forces ─► local/global iterations ─► stretch of every triangle
//        ├─ piece outside the cast's oriented box ─► kExtracted
//        ├─ stretch > abort ─► kAborted
//        ├─ step limit, or at rest and too slow to leave in time ─► kInfeasible
//        └─ else next step
//
// The score is the maximum principal stretch over all triangles and steps. Deterministic.
//
// Extraction search (issue 25): a piece is removable when *some* movement frees it, and a
// technician starts peeling where the mold gives most easily, at a free end. When the seed's pull
// stalls (the step limit reached with the piece still on the cast) and `extremity_starts` is set,
// the same piece (remesh, factorised system, heat flow) is pulled again from each of its k most
// protruding extremities in turn: farthest-point samples of the geodesic distance from its
// innermost vertex (a limb's tip, a horn, an ear), the moving forces reversed so the rings of the
// distance from the tip move towards it and the vertices nearest the tip are pulled. A start
// after one that freed the piece aborts once it stretches more than that one. A piece the seed's
// pull frees, or stretches past the abort, is never searched: its result is the seed's.

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "planner/extraction/extraction_cast.h"
#include "planner/mesh/indexed_mesh.h"

namespace flexcast {

/// Options of one extraction evaluation. Stiffnesses are relative to the lumped mass, forces are
/// accelerations as fractions of the cast's bounding-box diagonal per step², so the result does
/// not depend on the scale of the object.
struct ExtractionOptions {
  double target_edge_mm = 0;  ///< remesh so no edge exceeds 4/3 of this; 0 keeps the piece
  int max_steps = 600;        ///< step limit: past it the piece is infeasible
  double abort_stretch =
      std::numeric_limits<double>::infinity();  ///< stop once the stretch passes this
  int iterations_per_step = 10;         ///< projective-dynamics iterations per step (unfold: 20)
  double strain_stiffness = 20;         ///< in-plane strain weight / (lumped mass × diagonal²)
  double bending_stiffness = 0.02;      ///< bending weight relative to the strain weight
  double contact_stiffness = 1000;      ///< contact-plane weight / lumped mass
  bool contact = true;                  ///< keep the piece out of the cast (off: ablation only)
  double detach_acceleration = 2e-3;    ///< detaching acceleration at the surface, diagonals/step²
  double move_acceleration = 5e-3;      ///< largest moving acceleration, diagonals/step²
  double velocity_damping = 0.2;        ///< fraction of the velocity lost every step
  double inner_fraction = 0.3;          ///< share of vertices, farthest from the border, pulled
  double isoline_spacing = 1.0 / 20.0;  ///< geodesic isoline step, fraction of the bbox diagonal
  int record_frames_every = 0;          ///< keep the positions every N steps (0: none)
  /// When the seed's pull stalls, pull again from up to this many geodesic extremities, most
  /// protruding first, and keep the best (0: the seed's pull only; the unfold stage's order of
  /// starts is in planner/unfolder/retry_policy.h).
  int extremity_starts = 0;
  /// End a pull as infeasible once the piece cannot leave the cast's box before the step limit:
  /// not speeding up, and too slow for the remaining steps to carry its deepest vertex out (a
  /// piece at rest on the cast). Off: every stuck pull runs to the step limit (PatchGen's).
  bool stop_at_rest = false;
};

/// How an evaluation ended.
enum class ExtractionStatus {
  kExtracted,   ///< the piece left the cast's oriented bounding box
  kInfeasible,  ///< the step limit was reached with the piece still on the cast
  kAborted,     ///< the stretch exceeded `abort_stretch` (the optimiser's early abort)
};

/// Name of a status ("extracted", "infeasible", "aborted").
const char* extraction_status_name(ExtractionStatus status);

/// Score and record of one evaluation.
struct ExtractionResult {
  ExtractionStatus status = ExtractionStatus::kInfeasible;  ///< how it ended
  double max_principal_stretch = 1;      ///< over all triangles and steps (1 = no stretch)
  int steps = 0;                         ///< simulation steps taken
  std::vector<double> face_max_stretch;  ///< per input face: max over its simulation triangles
  IndexedMesh simulation_mesh;           ///< the remeshed piece at rest, mm
  std::vector<std::uint32_t> simulation_source_face;  ///< input face of every simulation triangle
  std::vector<double> simulation_face_max_stretch;    ///< per simulation triangle
  std::vector<std::vector<Eigen::Vector3d>>
      frames;                    ///< recorded positions (see record_frames_every)
  std::vector<int> frame_steps;  ///< step of every recorded frame
  int start = 0;  ///< the pull kept: 0 the seed's from the border, k >= 1 the peel from extremity k
  Eigen::Vector3d start_point_mm{0, 0,
                                 0};  ///< rest position of that extremity, mm (0 for the seed's)
  int starts_tried = 1;               ///< pulls simulated: the seed's and every peel
  /// True when the piece came off.
  bool extracted() const { return status == ExtractionStatus::kExtracted; }
};

/// Name of a start as recorded in cut_layout.json: "border" for 0 (the seed's pull),
/// "extremity K" for the peel from extremity K.
std::string extraction_start_name(int start);

/// Simulates pulling `piece` (faces on the cast surface, mm; boundary edges are its border and
/// cuts) off `cast`. Thread-safe: `cast` is only read. UsageError for bad options, InvalidMesh for
/// an empty or degenerate piece.
ExtractionResult simulate_extraction(const ExtractionCast& cast, const IndexedMesh& piece,
                                     const ExtractionOptions& options = {});

}  // namespace flexcast
