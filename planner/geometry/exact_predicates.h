#pragma once
// Exact orientation predicates on double coordinates: a floating-point evaluation with Shewchuk's
// static error bound and, when the bound cannot decide (nearly or exactly coplanar points), an
// exact evaluation by floating-point expansions (rationals from Boost.Multiprecision for
// coordinates beyond 1e±30). Results are the true sign of the determinant, never a rounding
// artefact.

#include <Eigen/Core>

namespace flexcast {

/// Sign (+1, 0, -1) of (b-a)×(c-a)·(d-a): +1 when d lies on the side the normal of abc points to.
int orient3d(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
             const Eigen::Vector3d& d);

/// Sign of (b-a)×(c-a) in the plane that drops coordinate `drop_axis` (0, 1 or 2).
int orient2d(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
             int drop_axis);

/// True when a, b and c are exactly collinear (or coincide).
bool collinear(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c);

}  // namespace flexcast
