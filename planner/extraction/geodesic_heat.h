#pragma once
// Geodesic distance from a piece's border by the heat method (Crane, Weischedel, Wardetzky 2013):
// diffuse heat from the border for a short time, normalise its gradient, and recover the distance
// whose gradient best matches it (one Poisson solve with the border held at zero).

#include <Eigen/Core>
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

}  // namespace flexcast
