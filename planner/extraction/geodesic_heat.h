#pragma once
// Geodesic distance from a piece's border by the heat method (Crane, Weischedel, Wardetzky 2013):
// diffuse heat from the border for a short time, normalise its gradient, and recover the distance
// whose gradient best matches it (one Poisson solve with the border held at zero). The same from
// any vertices of a piece (its extremities, issue 25), with the heat flow factorised once.

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "planner/mesh/indexed_mesh.h"

namespace flexcast {

/// Options of the heat-method geodesics.
struct GeodesicHeatOptions {
  double time_factor = 1.0;  ///< diffusion time as a multiple of the squared mean edge length
};

/// Distances and the unit direction of increasing distance.
struct GeodesicHeatResult {
  bool has_border = false;                     ///< false for a closed piece (all distances 0)
  std::vector<double> distance_mm;             ///< geodesic distance of every vertex to the border
  std::vector<Eigen::Vector3d> face_gradient;  ///< unit gradient of the distance per face
};

/// Geodesic distance of every vertex of `piece` from its boundary edges; SolverFailed if a
/// factorisation fails (a degenerate mesh).
GeodesicHeatResult geodesic_distance_from_border(const IndexedMesh& piece,
                                                 const GeodesicHeatOptions& options = {});

/// Geodesic distances of one mesh from any set of its vertices: the operators and the heat flow
/// are factorised once and shared by every query (the extraction search asks for several).
class GeodesicHeatSolver {
 public:
  /// Factorises the heat flow of `mesh` (kept by reference: it must outlive the solver);
  /// InvalidMesh for a mesh without faces, SolverFailed for a degenerate one.
  explicit GeodesicHeatSolver(const IndexedMesh& mesh, const GeodesicHeatOptions& options = {});
  ~GeodesicHeatSolver();
  /// Distance of every vertex from `sources` (held at zero; the border is free) and its unit
  /// gradient per face; `has_border` stays false. UsageError naming a source out of range; no
  /// sources give all distances 0.
  GeodesicHeatResult distance_from_vertices(const std::vector<std::uint32_t>& sources) const;

 private:
  struct Impl;
  const IndexedMesh& mesh_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace flexcast
