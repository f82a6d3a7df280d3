#pragma once
// In-plane deformation of a triangle: the 2×2 deformation gradient in the deformed triangle's own
// frame, its largest singular value (the maximum principal stretch, the seed's strain measure)
// and its closed-form polar rotation (the projection of projective dynamics' strain constraint).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/LU>

namespace flexcast {

/// Rest shape of a triangle: the inverse of its 2×2 edge matrix in a frame of its plane.
struct TriangleRest {
  Eigen::Matrix2d inverse_edges = Eigen::Matrix2d::Identity();  ///< Dm⁻¹, 1/mm
  double area_mm2 = 0;                                          ///< rest area
};

/// Rest shape of the triangle (a, b, c); zero area leaves the identity inverse.
TriangleRest triangle_rest(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                           const Eigen::Vector3d& c);

/// 3×2 deformation gradient F = [b−a, c−a] Dm⁻¹ of the current triangle.
Eigen::Matrix<double, 3, 2> deformation_gradient(const TriangleRest& rest, const Eigen::Vector3d& a,
                                                 const Eigen::Vector3d& b,
                                                 const Eigen::Vector3d& c);

/// Largest singular value of a 3×2 deformation gradient (closed form via its 2×2 Gram matrix).
double max_principal_stretch(const Eigen::Matrix<double, 3, 2>& f);

/// Closest 3×2 matrix with orthonormal columns to `f` (rotation part of its polar
/// decomposition, F (FᵀF)^(-1/2) in closed form; nearly degenerate F in a frame of its plane).
Eigen::Matrix<double, 3, 2> closest_rotation(const Eigen::Matrix<double, 3, 2>& f);

}  // namespace flexcast
