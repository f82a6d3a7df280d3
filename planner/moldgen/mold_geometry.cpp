#include "planner/moldgen/mold_geometry.h"

#include <algorithm>
#include <cmath>

namespace flexcast::mold_detail {

void PrimitiveGrid::insert(const Box3& box, std::uint32_t id) {
  const Eigen::Vector3i lo = cell_of(box.min), hi = cell_of(box.max);
  for (int x = lo.x(); x <= hi.x(); ++x)
    for (int y = lo.y(); y <= hi.y(); ++y)
      for (int z = lo.z(); z <= hi.z(); ++z) cells_[key(x, y, z)].push_back(id);
}

const std::vector<std::uint32_t>* PrimitiveGrid::near(const Eigen::Vector3d& p) const {
  const Eigen::Vector3i c = cell_of(p);
  const auto it = cells_.find(key(c.x(), c.y(), c.z()));
  return it == cells_.end() ? nullptr : &it->second;
}

Eigen::Vector3i PrimitiveGrid::cell_of(const Eigen::Vector3d& p) const {
  return {static_cast<int>(std::floor(p.x() / cell_)), static_cast<int>(std::floor(p.y() / cell_)),
          static_cast<int>(std::floor(p.z() / cell_))};
}

std::int64_t PrimitiveGrid::key(int x, int y, int z) {
  constexpr std::int64_t o = 1 << 20;
  return ((x + o) << 42) | ((y + o) << 21) | (z + o);
}

Box3 inflate(Box3 b, double r_mm) {
  b.min.array() -= r_mm;
  b.max.array() += r_mm;
  return b;
}

Box3 segment_box(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r_mm) {
  return inflate({a.cwiseMin(b), a.cwiseMax(b)}, r_mm);
}

double segment_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                        const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).norm();
}

// Ericson, Real-Time Collision Detection, 5.1.5: the Voronoi region of p decides the feature.
Eigen::Vector3d closest_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                    const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                                    Eigen::Vector3d* w) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return *w = {1, 0, 0}, a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return *w = {0, 1, 0}, b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 / (d1 - d3);
    return *w = {1 - v, v, 0}, a + v * ab;
  }
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return *w = {0, 0, 1}, c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double v = d2 / (d2 - d6);
    return *w = {1 - v, 0, v}, a + v * ac;
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double v = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return *w = {0, 1 - v, v}, b + v * (c - b);
  }
  const double denom = 1.0 / (va + vb + vc);
  const double v = vb * denom, u = vc * denom;
  return *w = {1 - v - u, v, u}, a + v * ab + u * ac;
}

}  // namespace flexcast::mold_detail
