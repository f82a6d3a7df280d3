#pragma once
// The one adapter that owns OpenVDB types (CONVENTIONS: keep the data structure apart from the
// algorithms): a narrow-band signed distance field of a closed mesh, and contouring of fields
// derived from it (the mold) or given on a box (the support) into triangle meshes.

#include <Eigen/Core>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "planner/geometry/aabb_tree.h"
#include "planner/mesh/indexed_mesh.h"

namespace flexcast {

/// Value of a derived field at a voxel centre `p_mm` whose base signed distance is `base_mm`;
/// negative inside the solid. Called from several threads at once.
using DerivedField = std::function<float(const Eigen::Vector3d& p_mm, float base_mm)>;

/// Value of a field at `p_mm`, negative inside the solid. Called from several threads at once.
using PointField = std::function<float(const Eigen::Vector3d& p_mm)>;

/// True at a voxel centre `p_mm` (base signed distance `base_mm`) whose surface keeps every
/// voxel's polygons. Called from several threads at once.
using DetailMask = std::function<bool(const Eigen::Vector3d& p_mm, float base_mm)>;

/// How contour_derived turns the zero level into triangles (OpenVDB's adaptive volumeToMesh).
struct ContourOptions {
  /// Largest distance of the mesh from the zero level, mm (0: no bound). Above 0 the contour is
  /// adaptive: the points of merged blocks are moved onto the zero level, and the blocks of any
  /// triangle still farther from it, or facing against the field's gradient, are meshed again
  /// finer, down to single voxels where needed
  double max_error_mm = 0;
  /// OpenVDB's adaptivity threshold in [0, 1] (0: a quad per voxel edge crossing; above 0, blocks
  /// of up to 8x8x8 voxels get one point where 1 - cos of any two of their normals is at most it);
  /// unset: contour_adaptivity(max_error_mm, voxel)
  std::optional<double> adaptivity;
  DetailMask detail;  ///< voxels near the zero level kept at adaptivity 0 (empty: none)
};

/// The adaptivity at which a chord across one merged block (8 voxels of `voxel_mm`) whose end
/// normals differ by the most allowed sags by `max_error_mm` from the arc: 1 - cos(theta) with
/// theta = max_error_mm / voxel_mm (sagitta = chord * theta / 8), at most 1.
double contour_adaptivity(double max_error_mm, double voxel_mm);

/// Signed distance to a closed mesh (negative inside), exact within a sparse narrow band.
class DistanceField {
 public:
  /// Samples the mesh's distance with voxels of `voxel_mm`, out to `outside_band_mm` outside
  /// and `inside_band_mm` inside (at least 3 voxels each).
  DistanceField(const IndexedMesh& mesh_mm, double voxel_mm, double outside_band_mm,
                double inside_band_mm);
  ~DistanceField();
  DistanceField(DistanceField&&) noexcept;
  DistanceField& operator=(DistanceField&&) noexcept;

  /// Voxel edge length, mm.
  double voxel_mm() const;
  /// Trilinearly interpolated signed distance, mm; clamped to the band outside it.
  double signed_distance_mm(const Eigen::Vector3d& p_mm) const;
  /// Unit gradient of the distance (outward surface normal near the surface).
  Eigen::Vector3d gradient(const Eigen::Vector3d& p_mm) const;
  /// Closest point on the zero level, found by stepping along the gradient.
  Eigen::Vector3d project_to_surface(const Eigen::Vector3d& p_mm) const;
  /// Volume where the distance is negative (box-filtered), millilitres.
  double inside_volume_ml() const;
  /// Active voxels in the band.
  std::size_t active_voxels() const;
  /// The zero level as an outward-oriented closed triangle mesh.
  IndexedMesh zero_surface() const;
  /// Contours `field` at 0 over the band plus the voxels inside `extra_boxes_mm`; the field
  /// must be positive at the edge of that region. Returns an outward-oriented mesh. When
  /// `probe_values` is given, it receives the sampled field, trilinearly interpolated as the
  /// contour sees it, at every point of `probes_mm` (positive: outside the solid). Where adaptive
  /// meshing leaves a vertex that is not manifold, the blocks around it are meshed again at full
  /// detail, so a closed manifold field gives a closed manifold mesh.
  IndexedMesh contour_derived(const std::vector<Box3>& extra_boxes_mm, const DerivedField& field,
                              const std::vector<Eigen::Vector3d>& probes_mm = {},
                              std::vector<double>* probe_values = nullptr,
                              const ContourOptions& contour = {}) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Contours `field` at 0 on a box sampled every `voxel_mm`; the field must be positive on the
/// box's faces. Returns an outward-oriented mesh.
IndexedMesh contour_box_field(const Box3& box_mm, double voxel_mm, const PointField& field);

/// Signed volume by the divergence theorem, millilitres (negative for inward orientation).
double signed_volume_ml(const IndexedMesh& mesh_mm);

}  // namespace flexcast
