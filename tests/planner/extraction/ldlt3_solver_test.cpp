// The three-column LDLᵀ solve gives Eigen's answer on a projective-dynamics-like system (mesh
// Laplacian plus mass) and refuses a matrix that is not positive definite.

#include "planner/extraction/ldlt3_solver.h"

#include <gtest/gtest.h>

#include <Eigen/SparseCholesky>
#include <random>

#include "tests/planner/helpers/test_meshes.h"

namespace flexcast {
namespace {

Eigen::SparseMatrix<double> laplacian_plus_mass(const IndexedMesh& mesh, double mass) {
  std::vector<Eigen::Triplet<double>> t;
  const auto n = static_cast<int>(mesh.positions.size());
  for (int i = 0; i < n; ++i) t.emplace_back(i, i, mass);
  for (const Triangle& f : mesh.triangles)
    for (int k = 0; k < 3; ++k) {
      const int a = static_cast<int>(f[k]), b = static_cast<int>(f[(k + 1) % 3]);
      t.emplace_back(a, a, 1.0);
      t.emplace_back(b, b, 1.0);
      t.emplace_back(a, b, -1.0);
      t.emplace_back(b, a, -1.0);
    }
  Eigen::SparseMatrix<double> a(n, n);
  a.setFromTriplets(t.begin(), t.end());
  return a;
}

TEST(SimulationLdlt3, MatchesEigenOnAMeshSystem) {
  const IndexedMesh sphere = testing::make_icosphere(10, 3);
  const Eigen::SparseMatrix<double> a = laplacian_plus_mass(sphere, 0.5);
  Ldlt3Solver solver;
  ASSERT_TRUE(solver.compute(a));
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> eigen(a);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  Ldlt3Solver::Columns3 b(a.rows(), 3);
  for (Eigen::Index i = 0; i < b.rows(); ++i)
    for (int c = 0; c < 3; ++c) b(i, c) = u(rng);
  const Ldlt3Solver::Columns3 x = solver.solve(b);
  const Ldlt3Solver::Columns3 expected = eigen.solve(b);
  EXPECT_LT((x - expected).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((a * x - b).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(SimulationLdlt3, RefusesAnIndefiniteMatrix) {
  Eigen::SparseMatrix<double> a(2, 2);
  a.insert(0, 0) = 1;
  a.insert(1, 1) = 0;
  Ldlt3Solver solver;
  EXPECT_FALSE(solver.compute(a));
  a.coeffRef(1, 1) = -2;
  EXPECT_FALSE(solver.compute(a));
}

}  // namespace
}  // namespace flexcast
