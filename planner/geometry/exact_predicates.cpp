#include "planner/geometry/exact_predicates.h"

#include <boost/multiprecision/cpp_int.hpp>
#include <cmath>
#include <initializer_list>
#include <limits>

#include "planner/geometry/expansion_arithmetic.h"

namespace flexcast {
namespace {

using Exact = boost::multiprecision::cpp_rational;

constexpr double kEpsilon = std::numeric_limits<double>::epsilon() / 2;  // Shewchuk's epsilon
constexpr double kOrient3dBound = (7.0 + 56.0 * kEpsilon) * kEpsilon;
constexpr double kOrient2dBound = (3.0 + 16.0 * kEpsilon) * kEpsilon;

template <typename T>
int sign_of(const T& v) {
  return v > 0 ? 1 : (v < 0 ? -1 : 0);
}

/// True when expansion arithmetic on these coordinates can neither overflow nor underflow: every
/// coordinate is 0 or has a magnitude in [1e-30, 1e30], so every product of three differences and
/// every rounding error of it is a multiple of about 2^-456 and below 2^300.
bool expansion_safe(std::initializer_list<const Eigen::Vector3d*> points) {
  for (const Eigen::Vector3d* p : points)
    for (int k = 0; k < 3; ++k) {
      const double m = std::fabs((*p)[k]);
      if (m > 1e30 || (m != 0.0 && m < 1e-30) || !std::isfinite(m)) return false;
    }
  return true;
}

/// Expansion of p*q - r*s for expansions of at most two terms; out has room for 16.
int two_by_two(const double* p, int pl, const double* q, int ql, const double* r, int rl,
               const double* s, int sl, double* out) {
  double x[8], y[8];
  const int xl = expansion::product(pl, p, ql, q, x);
  const int yl = expansion::product(rl, r, sl, s, y);
  expansion::negate(yl, y);
  return expansion::sum(xl, x, yl, y, out);
}

/// orient3d's exact sign by expansion arithmetic (same convention as orient3d).
int orient3d_expansion(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                       const Eigen::Vector3d& d) {
  double ad[3][2], bd[3][2], cd[3][2];
  int al[3], bl[3], cl[3];
  for (int k = 0; k < 3; ++k) {
    al[k] = expansion::difference(a[k], d[k], ad[k]);
    bl[k] = expansion::difference(b[k], d[k], bd[k]);
    cl[k] = expansion::difference(c[k], d[k], cd[k]);
  }
  // det = ad0 (bd1 cd2 - bd2 cd1) + bd0 (cd1 ad2 - cd2 ad1) + cd0 (ad1 bd2 - ad2 bd1)
  double m[3][16], t[3][64], s01[128], det[192];
  const int m0 = two_by_two(bd[1], bl[1], cd[2], cl[2], bd[2], bl[2], cd[1], cl[1], m[0]);
  const int m1 = two_by_two(cd[1], cl[1], ad[2], al[2], cd[2], cl[2], ad[1], al[1], m[1]);
  const int m2 = two_by_two(ad[1], al[1], bd[2], bl[2], ad[2], al[2], bd[1], bl[1], m[2]);
  const int t0 = expansion::product(m0, m[0], al[0], ad[0], t[0]);
  const int t1 = expansion::product(m1, m[1], bl[0], bd[0], t[1]);
  const int t2 = expansion::product(m2, m[2], cl[0], cd[0], t[2]);
  const int sl = expansion::sum(t0, t[0], t1, t[1], s01);
  const int dl = expansion::sum(sl, s01, t2, t[2], det);
  return -expansion::sign(dl, det);
}

/// orient2d's exact sign by expansion arithmetic.
int orient2d_expansion(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                       int u, int v) {
  double bu[2], cv[2], bv[2], cu[2], det[16];
  const int bul = expansion::difference(b[u], a[u], bu),
            cvl = expansion::difference(c[v], a[v], cv);
  const int bvl = expansion::difference(b[v], a[v], bv),
            cul = expansion::difference(c[u], a[u], cu);
  const int dl = two_by_two(bu, bul, cv, cvl, bv, bvl, cu, cul, det);
  return expansion::sign(dl, det);
}

int orient3d_exact(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                   const Eigen::Vector3d& d) {
  if (expansion_safe({&a, &b, &c, &d})) return orient3d_expansion(a, b, c, d);
  Exact ad[3], bd[3], cd[3];
  for (int k = 0; k < 3; ++k) {
    ad[k] = Exact(a[k]) - Exact(d[k]);
    bd[k] = Exact(b[k]) - Exact(d[k]);
    cd[k] = Exact(c[k]) - Exact(d[k]);
  }
  const Exact det = ad[0] * (bd[1] * cd[2] - bd[2] * cd[1]) +
                    bd[0] * (cd[1] * ad[2] - cd[2] * ad[1]) +
                    cd[0] * (ad[1] * bd[2] - ad[2] * bd[1]);
  return -sign_of(det);
}

}  // namespace

int orient3d(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
             const Eigen::Vector3d& d) {
  // det | a-d ; b-d ; c-d | is negative when d is above abc in our convention.
  const double adx = a.x() - d.x(), ady = a.y() - d.y(), adz = a.z() - d.z();
  const double bdx = b.x() - d.x(), bdy = b.y() - d.y(), bdz = b.z() - d.z();
  const double cdx = c.x() - d.x(), cdy = c.y() - d.y(), cdz = c.z() - d.z();
  const double bdxcdy = bdx * cdy, cdxbdy = cdx * bdy;
  const double cdxady = cdx * ady, adxcdy = adx * cdy;
  const double adxbdy = adx * bdy, bdxady = bdx * ady;
  const double det = adz * (bdxcdy - cdxbdy) + bdz * (cdxady - adxcdy) + cdz * (adxbdy - bdxady);
  const double permanent = (std::fabs(bdxcdy) + std::fabs(cdxbdy)) * std::fabs(adz) +
                           (std::fabs(cdxady) + std::fabs(adxcdy)) * std::fabs(bdz) +
                           (std::fabs(adxbdy) + std::fabs(bdxady)) * std::fabs(cdz);
  const double bound = kOrient3dBound * permanent;
  if (det > bound) return -1;
  if (-det > bound) return 1;
  // Four points with one equal coordinate (a flat region parallel to a coordinate plane) have a
  // zero column: exactly coplanar, decided without any arithmetic.
  for (int k = 0; k < 3; ++k)
    if (a[k] == d[k] && b[k] == d[k] && c[k] == d[k]) return 0;
  return orient3d_exact(a, b, c, d);
}

int orient2d(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
             int drop_axis) {
  const int u = (drop_axis + 1) % 3, v = (drop_axis + 2) % 3;
  const double left = (b[u] - a[u]) * (c[v] - a[v]);
  const double right = (b[v] - a[v]) * (c[u] - a[u]);
  const double det = left - right;
  const double bound = kOrient2dBound * (std::fabs(left) + std::fabs(right));
  if (det > bound) return 1;
  if (-det > bound) return -1;
  if ((a[u] == b[u] && a[u] == c[u]) || (a[v] == b[v] && a[v] == c[v])) return 0;  // a zero column
  if (expansion_safe({&a, &b, &c})) return orient2d_expansion(a, b, c, u, v);
  const Exact exact = (Exact(b[u]) - Exact(a[u])) * (Exact(c[v]) - Exact(a[v])) -
                      (Exact(b[v]) - Exact(a[v])) * (Exact(c[u]) - Exact(a[u]));
  return sign_of(exact);
}

bool collinear(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  return orient2d(a, b, c, 0) == 0 && orient2d(a, b, c, 1) == 0 && orient2d(a, b, c, 2) == 0;
}

}  // namespace flexcast
