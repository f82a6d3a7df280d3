#pragma once
// The cast object S as the extraction simulation sees it: a signed distance field (a dense grid
// sampled from exact closest points, plus exact Embree closest-point queries near the surface for
// contact planes) and its oriented bounding box. Built once per mesh and then shared read-only by
// every extraction evaluation, from any number of threads (the cut optimiser runs them on TBB).

#include <Eigen/Core>
#include <limits>
#include <memory>

#include "planner/mesh/indexed_mesh.h"

namespace flexcast {

/// Oriented bounding box: centre, orthonormal axes (columns) and half extents along them.
struct OrientedBox {
  Eigen::Vector3d centre{0, 0, 0};                     ///< box centre, mm
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();  ///< unit axes as columns
  Eigen::Vector3d half_extent_mm{0, 0, 0};             ///< half size along each axis, mm
  /// True if `p` lies inside or on the box.
  bool contains(const Eigen::Vector3d& p) const;
  /// True if the closed triangle (a, b, c) and the box share a point (separating axis test).
  bool intersects_triangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                           const Eigen::Vector3d& c) const;
};

/// Oriented bounding box of the vertices from the area-weighted covariance of the surface.
OrientedBox oriented_bounding_box(const IndexedMesh& mesh);

/// Closest point on the cast surface to a query point.
struct CastSurfacePoint {
  Eigen::Vector3d point{0, 0, 0};   ///< closest surface point, mm
  Eigen::Vector3d normal{0, 0, 1};  ///< outward unit normal there (angle-weighted pseudonormal)
  double signed_distance_mm = 0;    ///< distance to the surface, negative inside the cast
  std::uint32_t face = 0;           ///< cast face holding the closest point
};

/// Options of the cast's distance field.
struct ExtractionCastOptions {
  int grid_cells_longest = 48;  ///< distance-grid cells along the longest side of the padded box
};

/// The prebuilt, immutable cast: distance field, closest-point queries and oriented box.
class ExtractionCast {
 public:
  /// Builds from a closed, outward-oriented mesh in millimetres; InvalidMesh if it has no area.
  explicit ExtractionCast(const IndexedMesh& cast_mm, const ExtractionCastOptions& options = {});
  ~ExtractionCast();
  ExtractionCast(const ExtractionCast&) = delete;
  ExtractionCast& operator=(const ExtractionCast&) = delete;

  /// Diagonal of the cast's axis-aligned bounding box, mm.
  double bbox_diagonal_mm() const;
  /// Oriented bounding box of the cast (the "extracted" test of the simulation).
  const OrientedBox& oriented_box() const;
  /// Edge length of one distance-grid cell, mm.
  double grid_cell_mm() const;
  /// Signed distance interpolated from the grid (negative inside), mm; far outside the grid it
  /// grows with the distance to the grid's box.
  double grid_signed_distance_mm(const Eigen::Vector3d& p) const;
  /// Gradient of the interpolated grid distance (unnormalised, ≈ unit length).
  Eigen::Vector3d grid_distance_gradient(const Eigen::Vector3d& p) const;
  /// Exact closest point on the surface (Embree point query), thread-safe. `search_radius_mm`
  /// bounds the search (faster); when nothing lies within it the search is repeated unbounded.
  CastSurfacePoint closest_point(
      const Eigen::Vector3d& p,
      double search_radius_mm = std::numeric_limits<double>::infinity()) const;
  /// The cast mesh the field was built from, mm.
  const IndexedMesh& mesh() const;

 private:
  struct Impl;
  void build_point_query_scene();                     // Embree scene of the cast's triangles
  void sample_distance_grid(int grid_cells_longest);  // signed distances on the padded grid
  std::unique_ptr<Impl> impl_;
};

}  // namespace flexcast
