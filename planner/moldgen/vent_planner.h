#pragma once
// Casting orientation and air vents (seed 2.3.1). Directions are sampled on the sphere with
// spherical Fibonacci mapping (Keinert et al. 2015); for each, the cavity's local maxima that trap
// air are counted and the direction with the fewest wins. Shaking the mold by up to α lets air
// move along the surface on paths that descend no steeper than α, so every vertex v is associated
// with the maxima in S_v: the part of the surface connected to v and above the downward shaking
// cone of aperture π − 2α at v. A greedy minimum set cover then picks the openings; the first
// (best) pick is the pour hole, the others are air vents.

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

#include "planner/mesh/indexed_mesh.h"

namespace flexcast {

/// Options of plan_vents.
struct VentPlanOptions {
  int directions = 1000;                     ///< spherical Fibonacci samples (seed: >= 1000)
  double shaking_angle_deg = 10.0;           ///< α: tilt of a gentle hand shake of the mold
  std::optional<Eigen::Vector3d> forced_up;  ///< use this "up" instead of searching
  Eigen::Vector3d preferred_up{0, 0, 1};     ///< tie-break between equally good directions
};

/// Result of plan_vents; vertex indices refer to the analysed cavity surface.
struct VentPlan {
  Eigen::Vector3d up{0, 0, 1};                        ///< chosen casting "up" (unit)
  std::vector<std::uint32_t> maxima;                  ///< local maxima that trap air, along `up`
  std::size_t fewest_maxima = 0;                      ///< = maxima.size()
  std::size_t most_maxima = 0;                        ///< worst sampled direction, for the report
  std::vector<std::vector<std::uint32_t>> reachable;  ///< per vertex: indices into `maxima` in S_v
  std::uint32_t pour_vertex = 0;                      ///< vertex of the pour hole (best maximum)
  std::vector<std::uint32_t> vent_vertices;           ///< vertices that get an air vent
  std::size_t uncovered_vertices = 0;                 ///< vertices whose S_v holds no air maximum
};

/// Unit directions i = 0..n-1 of the spherical Fibonacci point set (Keinert et al. 2015, eq. 2).
std::vector<Eigen::Vector3d> spherical_fibonacci(int n);

/// Local maxima of height along `up` that trap air (outward normal pointing up); ties in height
/// broken by vertex index so a flat top counts once.
std::vector<std::uint32_t> air_trapping_maxima(const IndexedMesh& cavity_mm,
                                               const Eigen::Vector3d& up);

/// Plans orientation, pour hole and vents on a closed, outward-oriented cavity surface (mm).
VentPlan plan_vents(const IndexedMesh& cavity_mm, const VentPlanOptions& options = {});

}  // namespace flexcast
