#pragma once
// Exact sums and products of doubles as floating-point expansions (Shewchuk, "Adaptive Precision
// Floating-Point Arithmetic and Fast Robust Geometric Predicates", 1997): a value is a sum of
// non-overlapping doubles in increasing magnitude, and its sign is the sign of the largest one.
// Exact as long as nothing overflows or underflows (the callers check the magnitudes). Much
// faster than rational numbers: no allocation, a few dozen flops per operation, which is what
// the exactly coplanar triangles of flat regions need (their orientation is exactly zero, so the
// floating-point filter can never decide it).

#include <cmath>

namespace flexcast::expansion {

/// x + y == a + b exactly, x = fl(a + b).
inline void two_sum(double a, double b, double& x, double& y) {
  x = a + b;
  const double bv = x - a, av = x - bv;
  y = (a - av) + (b - bv);
}

/// x + y == a + b exactly, when |a| >= |b| (or a == 0).
inline void fast_two_sum(double a, double b, double& x, double& y) {
  x = a + b;
  y = b - (x - a);
}

/// x + y == a - b exactly.
inline void two_diff(double a, double b, double& x, double& y) {
  x = a - b;
  const double bv = a - x, av = x + bv;
  y = (a - av) + (bv - b);
}

/// x + y == a * b exactly (the fused multiply-add gives the rounding error).
inline void two_product(double a, double b, double& x, double& y) {
  x = a * b;
  y = std::fma(a, b, -x);
}

/// The difference a - b as an expansion of one or two terms in h; returns its length.
inline int difference(double a, double b, double* h) {
  double x, y;
  two_diff(a, b, x, y);
  if (y == 0.0) {
    h[0] = x;
    return 1;
  }
  h[0] = y;
  h[1] = x;
  return 2;
}

/// h = e + f (lengths >= 1); zero terms are dropped (a zero sum is one 0 term); returns h's length.
inline int sum(int elen, const double* e, int flen, const double* f, double* h) {
  int ei = 0, fi = 0, hi = 0;
  double q, qnew, hh;
  double enow = e[0], fnow = f[0];
  auto next_e = [&] { enow = ++ei < elen ? e[ei] : 0.0; };
  auto next_f = [&] { fnow = ++fi < flen ? f[fi] : 0.0; };
  if ((fnow > enow) == (fnow > -enow)) {
    q = enow;
    next_e();
  } else {
    q = fnow;
    next_f();
  }
  if (ei < elen && fi < flen) {
    if ((fnow > enow) == (fnow > -enow)) {
      fast_two_sum(enow, q, qnew, hh);
      next_e();
    } else {
      fast_two_sum(fnow, q, qnew, hh);
      next_f();
    }
    q = qnew;
    if (hh != 0.0) h[hi++] = hh;
    while (ei < elen && fi < flen) {
      if ((fnow > enow) == (fnow > -enow)) {
        two_sum(q, enow, qnew, hh);
        next_e();
      } else {
        two_sum(q, fnow, qnew, hh);
        next_f();
      }
      q = qnew;
      if (hh != 0.0) h[hi++] = hh;
    }
  }
  for (; ei < elen; next_e()) {
    two_sum(q, enow, qnew, hh);
    q = qnew;
    if (hh != 0.0) h[hi++] = hh;
  }
  for (; fi < flen; next_f()) {
    two_sum(q, fnow, qnew, hh);
    q = qnew;
    if (hh != 0.0) h[hi++] = hh;
  }
  if (q != 0.0 || hi == 0) h[hi++] = q;
  return hi;
}

/// h = e * b (length >= 1, h has room for 2 * elen); zero terms dropped; returns h's length.
inline int scale(int elen, const double* e, double b, double* h) {
  double q, hh, p1, p0, s;
  two_product(e[0], b, q, hh);
  int hi = 0;
  if (hh != 0.0) h[hi++] = hh;
  for (int i = 1; i < elen; ++i) {
    two_product(e[i], b, p1, p0);
    two_sum(q, p0, s, hh);
    if (hh != 0.0) h[hi++] = hh;
    fast_two_sum(p1, s, q, hh);
    if (hh != 0.0) h[hi++] = hh;
  }
  if (q != 0.0 || hi == 0) h[hi++] = q;
  return hi;
}

/// h = e * f for short f (flen <= 2; h has room for 2 * elen * flen); returns h's length.
inline int product(int elen, const double* e, int flen, const double* f, double* h) {
  if (flen == 1) return scale(elen, e, f[0], h);
  double a[64], b[64];
  const int alen = scale(elen, e, f[0], a);
  const int blen = scale(elen, e, f[1], b);
  return sum(alen, a, blen, b, h);
}

/// Negates an expansion in place.
inline void negate(int elen, double* e) {
  for (int i = 0; i < elen; ++i) e[i] = -e[i];
}

/// Sign (+1, 0, -1) of an expansion: the sign of its largest term.
inline int sign(int elen, const double* e) {
  const double top = e[elen - 1];
  return top > 0 ? 1 : (top < 0 ? -1 : 0);
}

}  // namespace flexcast::expansion
