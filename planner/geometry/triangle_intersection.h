#pragma once
// Exact intersection tests between closed triangles and segments, built only on the exact
// orientation predicates, with the cases a mesh produces: triangles sharing an edge or a vertex
// intersect only if they overlap beyond what they share.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>

namespace flexcast {

/// Three corner positions of a triangle.
using TriangleCorners = std::array<Eigen::Vector3d, 3>;

/// True if closed segment [p, q] meets the closed, non-degenerate triangle t.
bool segment_meets_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& q,
                            const TriangleCorners& t);

/// True if two closed, non-degenerate triangles with no shared corner meet (touching counts).
bool triangles_meet(const TriangleCorners& a, const TriangleCorners& b);

/// Triangles sharing an edge (s0, s1) with opposite corners `a_apex` and `b_apex`: true if they
/// overlap beyond the shared edge (coplanar and folded onto each other).
bool edge_neighbours_overlap(const Eigen::Vector3d& s0, const Eigen::Vector3d& s1,
                             const Eigen::Vector3d& a_apex, const Eigen::Vector3d& b_apex);

/// Triangles sharing only corner `v`, with opposite edges [a1, a2] and [b1, b2]: true if they
/// meet anywhere but at `v`.
bool vertex_neighbours_meet(const Eigen::Vector3d& v, const Eigen::Vector3d& a1,
                            const Eigen::Vector3d& a2, const Eigen::Vector3d& b1,
                            const Eigen::Vector3d& b2);

}  // namespace flexcast
