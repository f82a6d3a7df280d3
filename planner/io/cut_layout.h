#pragma once
// The cut layout: what the Unfolder (or PatchGen, before it lands) hands to MoldGen, stored as
// `cut_layout.json` (keys in DESIGN.md). Coordinates are millimetres, on the mesh scaled as
// recorded in `mesh`, so MoldGen can refuse a layout made for another mesh.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "planner/mesh/indexed_mesh.h"

namespace flexcast {

/// Number of random projections in MeshFingerprint::position_sketch_mm.
constexpr std::size_t kPositionSketchSize = 16;

/// Identifies the mesh a layout belongs to, so that MoldGen can refuse a layout made for another
/// mesh or for the same mesh at another scale. Positions are compared with a tolerance, not
/// hashed: a hash of rounded positions flips when a round trip through a text file (or a scale
/// carried as text) moves a coordinate across a rounding boundary. The sketch is a set of random
/// projections of the positions, each a sum over all vertices with a pseudo-random sign per
/// vertex, so moving any one vertex moves it by about as much as the vertex moved, while rounding
/// noise only adds up as the square root of the vertex count (see same_mesh).
struct MeshFingerprint {
  std::size_t vertices = 0;              ///< vertex count
  std::size_t faces = 0;                 ///< face count
  std::string topology_hash;             ///< FNV-1a 64 of the triangles' vertex indices, hex
  Eigen::Vector3d bbox_min_mm{0, 0, 0};  ///< bounding box corner, mm
  Eigen::Vector3d bbox_max_mm{0, 0, 0};  ///< opposite bounding box corner, mm
  std::array<double, kPositionSketchSize> position_sketch_mm{};  ///< random projections, mm
};

/// Fingerprint of a mesh already in millimetres.
MeshFingerprint mesh_fingerprint(const IndexedMesh& mesh_mm);

/// True when both fingerprints describe the same mesh at the same scale: same counts and
/// triangles, and positions equal within the precision of a 9-significant-digit text round trip.
bool same_mesh(const MeshFingerprint& a, const MeshFingerprint& b);

/// One line for people: "35002 vertices, 70000 faces, 120 x 80.5 x 60.2 mm".
std::string describe(const MeshFingerprint& fingerprint);

/// Cut::vertices of a point that is no mesh vertex (a smooth curve's point inside a face).
constexpr std::uint32_t kNoCutVertex = 0xffffffffu;

/// One cut: a polyline on the surface between two patches (or inside one piece): along mesh
/// edges as PatchGen drew it, or a smooth curve across faces (unfolder/cut_smoothing.h).
struct Cut {
  std::uint32_t id = 0;                         ///< index in CutLayout::cuts
  std::array<std::int32_t, 2> patches{-1, -1};  ///< the patches it separates (initial ids)
  std::vector<std::uint32_t> vertices;          ///< mesh vertex of every point (kNoCutVertex: none)
  std::vector<Eigen::Vector3d> points_mm;       ///< points of the polyline, mm
  double length_mm = 0;                         ///< polyline length
  std::vector<std::uint32_t> staircase_vertices;  ///< mesh-edge chain a smooth curve came from
  std::vector<std::uint32_t> faces;  ///< face under every point of a smooth curve (else empty)
};

/// A mold piece that does not come off within the limit, as `cut_layout.json` lists it.
struct InfeasiblePiece {
  std::size_t piece = 0;  ///< index of the piece (as in piece_of_face)
  double stretch = 0;     ///< worst principal stretch seen (+inf: it stayed on the cast)
  std::string reason;  ///< for people: "stretches to 1.62" or "stays on the cast after 600 steps"
};

/// The whole layout.
struct CutLayout {
  std::string mesh_file;                    ///< input mesh path as given
  double scale_to_mm = 1.0;                 ///< factor from file units to mm
  MeshFingerprint mesh;                     ///< the mesh (in mm) the layout is for
  std::vector<Cut> cuts;                    ///< cuts to make in the mold
  double total_cut_length_mm = 0;           ///< sum of cut lengths
  std::vector<std::int32_t> piece_of_face;  ///< mold piece of every face
  std::size_t pieces = 0;                   ///< number of mold pieces
  std::size_t initial_patches = 0;          ///< patches PatchGen started from
  double max_stretch = 0;                   ///< worst principal stretch of the extraction
  double max_stretch_limit = 0;             ///< feasibility limit used
  Eigen::Vector3d orientation_up{0, 0, 1};  ///< casting "up" direction (unit)
  std::vector<double> face_max_stretch;     ///< per-face maximum stretch (may be empty)
  std::vector<std::string> piece_pull;      ///< per piece: "standard" or "gentle" pull (or empty)
  /// Per piece: the start of the pull that freed it, "border" or "extremity K" (or empty).
  std::vector<std::string> extraction_start;
  bool feasible = true;  ///< every piece comes off within the limit (the gate's verdict)
  std::vector<InfeasiblePiece> infeasible_pieces;  ///< the pieces that do not (empty when feasible)
  std::vector<double>
      piece_max_stretch;            ///< per piece, as optimised (+inf: stays on; may be empty)
  bool verified = false;            ///< re-simulated on a discretisation it was not optimised on
  double verified_max_stretch = 0;  ///< worst stretch of that verification (+inf: a piece stays on)
  double verified_edge_mm = 0;      ///< edge length of the verification's remesh, mm (0: none)
  std::vector<double> piece_verified_stretch;  ///< per piece, from the verification (may be empty)
  std::size_t restored_cuts = 0;               ///< cuts the verification put back (undone merges)
  double tortuosity = 0;  ///< cut length / length resampled every 5 mm, cuts over 10 mm (0: none)
  double staircase_tortuosity = 0;  ///< the same of the mesh-edge cuts before smoothing (0: none)
};

/// Why `layout` must not be built into a mold: each infeasible piece with its stretch and the
/// limit, a recorded stretch over the limit, a failed verification. Empty when it may.
std::vector<std::string> layout_refusals(const CutLayout& layout);

/// Tortuosity of cut polylines (issue 17): their length over the length of the polyline through
/// their points resampled every `step_mm` of arc length, over the cuts longer than `min_length_mm`,
/// weighted by length (1 = straight at that scale; 0 when no cut is long enough).
double cut_tortuosity(const std::vector<Cut>& cuts, double step_mm = 5.0,
                      double min_length_mm = 10.0);

/// Writes `cut_layout.json` atomically (temporary file, then rename); IoError on failure.
void write_cut_layout(const CutLayout& layout, const std::filesystem::path& path);

/// Reads `cut_layout.json`; IoError if unreadable, InvalidMesh naming the key if malformed.
CutLayout read_cut_layout(const std::filesystem::path& path);

}  // namespace flexcast
