#include "planner/extraction/ldlt3_solver.h"

#include <Eigen/SparseCholesky>
#include <cmath>

namespace flexcast {

bool Ldlt3Solver::compute(const Eigen::SparseMatrix<double>& a) {
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(a);
  if (ldlt.info() != Eigen::Success) return false;
  const auto n = static_cast<int>(a.rows());
  // Eigen solves with P·b first: (P b)[P.indices()[i]] = b[i].
  permutation_.assign(static_cast<std::size_t>(n), 0);
  for (int i = 0; i < n; ++i)
    permutation_[static_cast<std::size_t>(ldlt.permutationP().indices()[i])] = i;
  const Eigen::SparseMatrix<double>& l = ldlt.matrixL().nestedExpression();
  outer_.assign(l.outerIndexPtr(), l.outerIndexPtr() + n + 1);
  inner_.clear();
  values_.clear();
  std::vector<int> compact_outer(static_cast<std::size_t>(n) + 1, 0);
  for (int j = 0; j < n; ++j) {
    for (Eigen::SparseMatrix<double>::InnerIterator it(l, j); it; ++it)
      if (it.row() > j) {
        inner_.push_back(static_cast<int>(it.row()));
        values_.push_back(it.value());
      }
    compact_outer[static_cast<std::size_t>(j) + 1] = static_cast<int>(inner_.size());
  }
  outer_ = std::move(compact_outer);
  inverse_diagonal_.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const double d = ldlt.vectorD()[i];
    if (!(d > 0) || !std::isfinite(d)) return false;  // not positive definite
    inverse_diagonal_[static_cast<std::size_t>(i)] = 1.0 / d;
  }
  return true;
}

Ldlt3Solver::Columns3 Ldlt3Solver::solve(const Columns3& b) const {
  Columns3 x;
  std::vector<double> work;
  solve(b, x, work);
  return x;
}

void Ldlt3Solver::solve(const Columns3& b, Columns3& x, std::vector<double>& work) const {
  const std::size_t n = permutation_.size();
  work.resize(3 * n);  // vertex-major: x, y, z of vertex i at 3i
  double* y = work.data();
  for (std::size_t i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) y[3 * i + c] = b(permutation_[i], c);
  // L y = P b, column by column.
  for (std::size_t j = 0; j < n; ++j) {
    const double y0 = y[3 * j], y1 = y[3 * j + 1], y2 = y[3 * j + 2];
    for (int p = outer_[j]; p < outer_[j + 1]; ++p) {
      double* yi = y + 3 * static_cast<std::size_t>(inner_[p]);
      const double v = values_[p];
      yi[0] -= v * y0;
      yi[1] -= v * y1;
      yi[2] -= v * y2;
    }
  }
  for (std::size_t j = 0; j < n; ++j)
    for (int c = 0; c < 3; ++c) y[3 * j + c] *= inverse_diagonal_[j];
  // Lᵀ x = D⁻¹ y, from the last row up.
  for (std::size_t j = n; j-- > 0;) {
    double s0 = y[3 * j], s1 = y[3 * j + 1], s2 = y[3 * j + 2];
    for (int p = outer_[j]; p < outer_[j + 1]; ++p) {
      const double* yi = y + 3 * static_cast<std::size_t>(inner_[p]);
      const double v = values_[p];
      s0 -= v * yi[0];
      s1 -= v * yi[1];
      s2 -= v * yi[2];
    }
    y[3 * j] = s0;
    y[3 * j + 1] = s1;
    y[3 * j + 2] = s2;
  }
  x.resize(static_cast<Eigen::Index>(n), 3);
  for (std::size_t i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) x(permutation_[i], c) = y[3 * i + c];
}

}  // namespace flexcast
