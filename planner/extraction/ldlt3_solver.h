#pragma once
// The projective-dynamics global step solves one prefactored system for x, y and z together.
// Eigen's sparse LDLᵀ factorises it; its solve walks the factor once per column, and the
// simulation spends most of its time there. This solver walks the factor once for all three
// columns (three multiply-adds per stored entry), in the same order as Eigen, so results match.

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <vector>

namespace flexcast {

/// Sparse symmetric positive-definite solver for n×3 right-hand sides (LDLᵀ with AMD ordering).
class Ldlt3Solver {
 public:
  /// n×3, one row per unknown (x, y, z of a vertex next to each other, as the solve walks them).
  using Columns3 = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;

  /// Factorises `a` (symmetric, lower part used); false if it is not positive definite.
  bool compute(const Eigen::SparseMatrix<double>& a);
  /// Solves A X = B for the three columns of `b`. Safe to call from several threads.
  Columns3 solve(const Columns3& b) const;
  /// The same solve into `x` (resized), with `work` as scratch: no allocation once both are sized.
  void solve(const Columns3& b, Columns3& x, std::vector<double>& work) const;

 private:
  std::vector<int> permutation_;    // row i of the permuted system is row permutation_[i] of A
  std::vector<int> outer_, inner_;  // strictly lower factor L, compressed columns
  std::vector<double> values_;
  std::vector<double> inverse_diagonal_;
};

}  // namespace flexcast
