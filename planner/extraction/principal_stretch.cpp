#include "planner/extraction/principal_stretch.h"

#include <cmath>

namespace flexcast {

TriangleRest triangle_rest(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                           const Eigen::Vector3d& c) {
  TriangleRest rest;
  const Eigen::Vector3d e1 = b - a, e2 = c - a;
  const double l1 = e1.norm();
  const double twice_area = e1.cross(e2).norm();
  rest.area_mm2 = 0.5 * twice_area;
  if (l1 <= 0 || twice_area <= 0) return rest;
  const Eigen::Vector3d x = e1 / l1;
  const Eigen::Vector3d y = (e1.cross(e2)).cross(e1).normalized();
  Eigen::Matrix2d dm;
  dm << l1, e2.dot(x), 0, e2.dot(y);
  rest.inverse_edges = dm.inverse();
  return rest;
}

Eigen::Matrix<double, 3, 2> deformation_gradient(const TriangleRest& rest, const Eigen::Vector3d& a,
                                                 const Eigen::Vector3d& b,
                                                 const Eigen::Vector3d& c) {
  Eigen::Matrix<double, 3, 2> ds;
  ds.col(0) = b - a;
  ds.col(1) = c - a;
  return ds * rest.inverse_edges;
}

double max_principal_stretch(const Eigen::Matrix<double, 3, 2>& f) {
  // Eigenvalues of C = FᵀF (2×2 symmetric): (tr ± sqrt(tr² − 4 det)) / 2.
  const double c00 = f.col(0).squaredNorm(), c11 = f.col(1).squaredNorm(),
               c01 = f.col(0).dot(f.col(1));
  const double half_trace = 0.5 * (c00 + c11);
  const double half_gap = std::sqrt(0.25 * (c00 - c11) * (c00 - c11) + c01 * c01);
  return std::sqrt(half_trace + half_gap);
}

namespace {

// The rotation in the plane of F's columns, from an orthonormal frame of that plane: exact for
// nearly degenerate F too, at four square roots and eight divisions.
Eigen::Matrix<double, 3, 2> closest_rotation_in_frame(const Eigen::Matrix<double, 3, 2>& f) {
  // Orthonormal frame (u, v) of the plane spanned by F's columns, F = [u v] F2 with F2 2×2.
  Eigen::Vector3d u = f.col(0);
  const double lu = u.norm();
  if (lu < 1e-300) {
    Eigen::Matrix<double, 3, 2> id = Eigen::Matrix<double, 3, 2>::Zero();
    id(0, 0) = id(1, 1) = 1;
    return id;
  }
  u /= lu;
  Eigen::Vector3d v = f.col(1) - f.col(1).dot(u) * u;
  if (v.norm() < 1e-12 * lu) {
    v = u.unitOrthogonal();
  } else {
    v.normalize();
  }
  const double a = f.col(0).dot(u), b = f.col(1).dot(u), c = f.col(0).dot(v), d = f.col(1).dot(v);
  // Closed-form 2×2 polar rotation: angle of (a + d, c − b). When det F2 < 0 (a flipped triangle)
  // this is still the closest rotation.
  double cs = a + d, sn = c - b;
  const double r = std::sqrt(cs * cs + sn * sn);
  if (r < 1e-300) {
    cs = 1;
    sn = 0;
  } else {
    cs /= r;
    sn /= r;
  }
  Eigen::Matrix<double, 3, 2> out;
  out.col(0) = cs * u + sn * v;
  out.col(1) = -sn * u + cs * v;
  return out;
}

}  // namespace

Eigen::Matrix<double, 3, 2> closest_rotation(const Eigen::Matrix<double, 3, 2>& f) {
  // R = F (FᵀF)^(-1/2). For the 2×2 Gram matrix C with s = √det C, √C = (C + s I) / t with
  // t = √(tr C + 2 s), so (√C)⁻¹ = adj(C + s I) / (s t): two square roots and one division. The
  // projective-dynamics local step calls this for every triangle in every iteration.
  const double c00 = f.col(0).squaredNorm(), c11 = f.col(1).squaredNorm(),
               c01 = f.col(0).dot(f.col(1));
  const double det = c00 * c11 - c01 * c01;
  // Below sin² of the angle between the columns of 1e-8, det C loses its digits to cancellation.
  if (!(det > 1e-8 * c00 * c11)) return closest_rotation_in_frame(f);
  const double s = std::sqrt(det);
  const double scale = 1.0 / (s * std::sqrt(c00 + c11 + 2 * s));
  Eigen::Matrix<double, 3, 2> out;
  out.col(0) = ((c11 + s) * scale) * f.col(0) - (c01 * scale) * f.col(1);
  out.col(1) = ((c00 + s) * scale) * f.col(1) - (c01 * scale) * f.col(0);
  return out;
}

}  // namespace flexcast
