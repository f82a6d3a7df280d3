#include "planner/extraction/geodesic_heat.h"

#include <Eigen/SparseCholesky>
#include <algorithm>

#include "planner/errors.h"
#include "planner/extraction/shell_operators.h"

namespace flexcast {
namespace {

// Gradient of a piecewise-linear function on one triangle: (1/2A) Σ u_i (n × e_i), e_i opposite i.
Eigen::Vector3d face_gradient_of(const IndexedMesh& mesh, const Triangle& t,
                                 const std::vector<double>& u) {
  const Eigen::Vector3d& p0 = mesh.positions[t[0]];
  const Eigen::Vector3d& p1 = mesh.positions[t[1]];
  const Eigen::Vector3d& p2 = mesh.positions[t[2]];
  const Eigen::Vector3d normal = (p1 - p0).cross(p2 - p0);
  const double twice_area = normal.norm();
  if (twice_area <= 0) return Eigen::Vector3d::Zero();
  const Eigen::Vector3d n = normal / twice_area;
  return (u[t[0]] * n.cross(p2 - p1) + u[t[1]] * n.cross(p0 - p2) + u[t[2]] * n.cross(p1 - p0)) /
         twice_area;
}

}  // namespace

GeodesicHeatResult geodesic_distance_from_border(const IndexedMesh& piece,
                                                 const GeodesicHeatOptions& options) {
  const std::size_t n = piece.positions.size();
  GeodesicHeatResult result;
  result.distance_mm.assign(n, 0.0);
  result.face_gradient.assign(piece.triangles.size(), Eigen::Vector3d::Zero());
  const ShellOperators ops = build_shell_operators(piece);
  if (ops.border_vertex_count == 0 || n == 0) return result;
  result.has_border = true;

  // 1. Heat flow: (M + t L) u = M u0, u0 = 1 on the border.
  const double t = options.time_factor * ops.mean_edge_mm * ops.mean_edge_mm;
  Eigen::SparseMatrix<double> heat = t * ops.laplacian;
  Eigen::VectorXd rhs(n);
  for (std::size_t i = 0; i < n; ++i) {
    heat.coeffRef(i, i) += ops.vertex_area_mm2[i];
    rhs[i] = ops.border_vertex[i] ? ops.vertex_area_mm2[i] : 0.0;
  }
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> heat_solver(heat);
  if (heat_solver.info() != Eigen::Success)
    throw SolverFailed(
        "heat-method geodesics: the heat matrix could not be factorised (degenerate piece)");
  const Eigen::VectorXd u_vec = heat_solver.solve(rhs);
  const std::vector<double> u(u_vec.data(), u_vec.data() + n);

  // 2. Unit field X = -∇u/|∇u| and its integrated divergence per vertex.
  Eigen::VectorXd divergence = Eigen::VectorXd::Zero(n);
  for (std::size_t f = 0; f < piece.triangles.size(); ++f) {
    const Triangle& tri = piece.triangles[f];
    const Eigen::Vector3d g = face_gradient_of(piece, tri, u);
    if (g.norm() <= 0) continue;
    const Eigen::Vector3d x = -g.normalized();
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d& pi = piece.positions[tri[k]];
      const Eigen::Vector3d& p1 = piece.positions[tri[(k + 1) % 3]];
      const Eigen::Vector3d& p2 = piece.positions[tri[(k + 2) % 3]];
      const double cot1 = clamped_cotangent(pi - p2, p1 - p2);  // angle opposite edge i→1
      const double cot2 = clamped_cotangent(pi - p1, p2 - p1);  // angle opposite edge i→2
      divergence[tri[k]] += 0.5 * (cot1 * (p1 - pi).dot(x) + cot2 * (p2 - pi).dot(x));
    }
  }

  // 3. Poisson: L φ = -div X with φ = 0 on the border (reduced to the inner vertices).
  std::vector<int> inner_index(n, -1);
  int inner = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (!ops.border_vertex[i]) inner_index[i] = inner++;
  if (inner > 0) {
    std::vector<Eigen::Triplet<double>> triplets;
    for (int k = 0; k < ops.laplacian.outerSize(); ++k)
      for (Eigen::SparseMatrix<double>::InnerIterator it(ops.laplacian, k); it; ++it) {
        const int r = inner_index[it.row()], c = inner_index[it.col()];
        if (r >= 0 && c >= 0) triplets.emplace_back(r, c, it.value());
      }
    Eigen::SparseMatrix<double> reduced(inner, inner);
    reduced.setFromTriplets(triplets.begin(), triplets.end());
    for (int i = 0; i < inner; ++i)
      reduced.coeffRef(i, i) += 1e-12 * ops.mean_edge_mm * ops.mean_edge_mm;
    Eigen::VectorXd b(inner);
    for (std::size_t i = 0; i < n; ++i)
      if (inner_index[i] >= 0) b[inner_index[i]] = -divergence[i];
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> poisson(reduced);
    if (poisson.info() != Eigen::Success)
      throw SolverFailed(
          "heat-method geodesics: the Poisson matrix could not be factorised (an inner "
          "component of the piece does not touch its border)");
    const Eigen::VectorXd phi = poisson.solve(b);
    for (std::size_t i = 0; i < n; ++i)
      if (inner_index[i] >= 0) result.distance_mm[i] = std::max(0.0, phi[inner_index[i]]);
  }
  for (std::size_t f = 0; f < piece.triangles.size(); ++f) {
    const Eigen::Vector3d g = face_gradient_of(piece, piece.triangles[f], result.distance_mm);
    result.face_gradient[f] =
        g.norm() > 0 ? Eigen::Vector3d(g.normalized()) : Eigen::Vector3d::Zero();
  }
  return result;
}

}  // namespace flexcast
