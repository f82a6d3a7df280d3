#include "planner/geometry/triangle_intersection.h"

#include <cmath>

#include "planner/geometry/exact_predicates.h"

namespace flexcast {
namespace {

/// Axis to drop when projecting a triangle's plane to 2D: the normal's largest component.
int dominant_axis(const TriangleCorners& t) {
  const Eigen::Vector3d n = (t[1] - t[0]).cross(t[2] - t[0]);
  const Eigen::Vector3d m = n.cwiseAbs();
  if (m.x() >= m.y() && m.x() >= m.z()) return 0;
  return m.y() >= m.z() ? 1 : 2;
}

bool on_segment_2d(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                   int axis) {
  const int u = (axis + 1) % 3, v = (axis + 2) % 3;
  return std::min(a[u], b[u]) <= p[u] && p[u] <= std::max(a[u], b[u]) &&
         std::min(a[v], b[v]) <= p[v] && p[v] <= std::max(a[v], b[v]);
}

/// Whether segments [p, q] and [a, b] meet, from the signs d1 = orient2d(a, b, p), d2 =
/// orient2d(a, b, q), d3 = orient2d(p, q, a), d4 = orient2d(p, q, b) (computed once by the caller).
bool segments_meet_2d(const Eigen::Vector3d& p, const Eigen::Vector3d& q, const Eigen::Vector3d& a,
                      const Eigen::Vector3d& b, int axis, int d1, int d2, int d3, int d4) {
  if (d1 * d2 < 0 && d3 * d4 < 0) return true;
  return (d1 == 0 && on_segment_2d(p, a, b, axis)) || (d2 == 0 && on_segment_2d(q, a, b, axis)) ||
         (d3 == 0 && on_segment_2d(a, p, q, axis)) || (d4 == 0 && on_segment_2d(b, p, q, axis));
}

/// True when the three signs of a point against a triangle's edges put it in the closed triangle.
bool inside_from_signs(int s0, int s1, int s2) {
  return !((s0 < 0 || s1 < 0 || s2 < 0) && (s0 > 0 || s1 > 0 || s2 > 0));
}

/// Segment and triangle in one plane: nine orientations (the segment's ends against the edges,
/// the corners against the segment) decide every case. Flat regions make this the common case.
bool coplanar_segment_meets_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& q,
                                     const TriangleCorners& t) {
  const int axis = dominant_axis(t);
  int sp[3], sq[3], st[3];  // per edge e: p and q against edge e; corner e against pq
  for (int e = 0; e < 3; ++e) {
    sp[e] = orient2d(t[e], t[(e + 1) % 3], p, axis);
    sq[e] = orient2d(t[e], t[(e + 1) % 3], q, axis);
  }
  if (inside_from_signs(sp[0], sp[1], sp[2]) || inside_from_signs(sq[0], sq[1], sq[2])) return true;
  for (int e = 0; e < 3; ++e) st[e] = orient2d(p, q, t[e], axis);
  for (int e = 0; e < 3; ++e)
    if (segments_meet_2d(p, q, t[e], t[(e + 1) % 3], axis, sp[e], sq[e], st[e], st[(e + 1) % 3]))
      return true;
  return false;
}

/// Two triangles in one plane, without shared corners: eighteen orientations (each corner
/// against the other triangle's edges) decide whether a corner lies in the other triangle or
/// two edges meet.
bool coplanar_triangles_meet(const TriangleCorners& a, const TriangleCorners& b) {
  const int axis = dominant_axis(a);
  int sa[3][3], sb[3][3];  // sa[e][k]: corner k of b against edge e of a; sb likewise
  for (int e = 0; e < 3; ++e)
    for (int k = 0; k < 3; ++k) {
      sa[e][k] = orient2d(a[e], a[(e + 1) % 3], b[k], axis);
      sb[e][k] = orient2d(b[e], b[(e + 1) % 3], a[k], axis);
    }
  for (int k = 0; k < 3; ++k)
    if (inside_from_signs(sa[0][k], sa[1][k], sa[2][k]) ||
        inside_from_signs(sb[0][k], sb[1][k], sb[2][k]))
      return true;
  for (int e = 0; e < 3; ++e)
    for (int f = 0; f < 3; ++f)
      if (segments_meet_2d(b[f], b[(f + 1) % 3], a[e], a[(e + 1) % 3], axis, sa[e][f],
                           sa[e][(f + 1) % 3], sb[f][e], sb[f][(e + 1) % 3]))
        return true;
  return false;
}

}  // namespace

bool segment_meets_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& q,
                            const TriangleCorners& t) {
  const int op = orient3d(t[0], t[1], t[2], p);
  const int oq = orient3d(t[0], t[1], t[2], q);
  if (op == 0 && oq == 0) return coplanar_segment_meets_triangle(p, q, t);
  if (op * oq > 0) return false;
  // The segment crosses the plane at exactly one point; the line pq passes through the closed
  // triangle iff it is on the same side of all three edges.
  return inside_from_signs(orient3d(p, q, t[0], t[1]), orient3d(p, q, t[1], t[2]),
                           orient3d(p, q, t[2], t[0]));
}

bool triangles_meet(const TriangleCorners& a, const TriangleCorners& b) {
  // Separating planes first: all corners of one strictly on one side of the other's plane.
  int sb[3], sa[3];
  for (int k = 0; k < 3; ++k) sb[k] = orient3d(a[0], a[1], a[2], b[k]);
  if ((sb[0] > 0 && sb[1] > 0 && sb[2] > 0) || (sb[0] < 0 && sb[1] < 0 && sb[2] < 0)) return false;
  for (int k = 0; k < 3; ++k) sa[k] = orient3d(b[0], b[1], b[2], a[k]);
  if ((sa[0] > 0 && sa[1] > 0 && sa[2] > 0) || (sa[0] < 0 && sa[1] < 0 && sa[2] < 0)) return false;
  if (sb[0] == 0 && sb[1] == 0 && sb[2] == 0) return coplanar_triangles_meet(a, b);
  // The intersection, if any, has its ends on edges of a or b.
  for (int e = 0; e < 3; ++e) {
    if (segment_meets_triangle(a[e], a[(e + 1) % 3], b)) return true;
    if (segment_meets_triangle(b[e], b[(e + 1) % 3], a)) return true;
  }
  return false;
}

bool edge_neighbours_overlap(const Eigen::Vector3d& s0, const Eigen::Vector3d& s1,
                             const Eigen::Vector3d& a_apex, const Eigen::Vector3d& b_apex) {
  if (orient3d(s0, s1, a_apex, b_apex) != 0) return false;
  const int axis = dominant_axis({s0, s1, a_apex});
  return orient2d(s0, s1, a_apex, axis) == orient2d(s0, s1, b_apex, axis);
}

bool vertex_neighbours_meet(const Eigen::Vector3d& v, const Eigen::Vector3d& a1,
                            const Eigen::Vector3d& a2, const Eigen::Vector3d& b1,
                            const Eigen::Vector3d& b2) {
  // a1 and a2 strictly on one side of b's plane: a meets that plane at v only, so it meets b
  // nowhere else (the common case, decided with two orientations instead of four).
  if (orient3d(v, b1, b2, a1) * orient3d(v, b1, b2, a2) > 0) return false;
  return segment_meets_triangle(a1, a2, {v, b1, b2}) || segment_meets_triangle(b1, b2, {v, a1, a2});
}

}  // namespace flexcast
