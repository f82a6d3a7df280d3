#include "planner/extraction/geodesic_heat.h"

#include <Eigen/SparseCholesky>
#include <algorithm>
#include <memory>
#include <string>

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

// The heat flow's factorised matrix M + t L of one mesh, shared by every set of sources.
struct HeatFlow {
  ShellOperators ops;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver;
};

void factorise_heat_flow(const IndexedMesh& piece, const GeodesicHeatOptions& options,
                         HeatFlow& flow) {
  const double t = options.time_factor * flow.ops.mean_edge_mm * flow.ops.mean_edge_mm;
  Eigen::SparseMatrix<double> heat = t * flow.ops.laplacian;
  for (std::size_t i = 0; i < piece.positions.size(); ++i)
    heat.coeffRef(i, i) += flow.ops.vertex_area_mm2[i];
  flow.solver.compute(heat);
  if (flow.solver.info() != Eigen::Success)
    throw SolverFailed(
        "heat-method geodesics: the heat matrix could not be factorised (degenerate piece)");
}

// Integrated divergence per vertex of the unit field X = -∇u/|∇u|.
Eigen::VectorXd unit_field_divergence(const IndexedMesh& piece, const std::vector<double>& u) {
  Eigen::VectorXd divergence = Eigen::VectorXd::Zero(piece.positions.size());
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
  return divergence;
}

// Poisson: L φ = -div X with φ = 0 on the sources (reduced to the other vertices).
void solve_poisson(const ShellOperators& ops, const std::vector<char>& source,
                   const Eigen::VectorXd& divergence, std::vector<double>& distance_mm) {
  const std::size_t n = source.size();
  std::vector<int> inner_index(n, -1);
  int inner = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (!source[i]) inner_index[i] = inner++;
  if (inner == 0) return;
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
        "component of the piece does not touch its sources)");
  const Eigen::VectorXd phi = poisson.solve(b);
  for (std::size_t i = 0; i < n; ++i)
    if (inner_index[i] >= 0) distance_mm[i] = std::max(0.0, phi[inner_index[i]]);
}

// Distance from the vertices with `source` set: heat from them (each weighted by `heat_weight`),
// the unit field, the Poisson solve, and the distance's unit gradient per face.
GeodesicHeatResult distance_from_sources(const IndexedMesh& piece, const HeatFlow& flow,
                                         const std::vector<char>& source,
                                         const std::vector<double>& heat_weight) {
  const std::size_t n = piece.positions.size();
  GeodesicHeatResult result;
  result.distance_mm.assign(n, 0.0);
  result.face_gradient.assign(piece.triangles.size(), Eigen::Vector3d::Zero());
  Eigen::VectorXd rhs(n);
  for (std::size_t i = 0; i < n; ++i) rhs[i] = source[i] ? heat_weight[i] : 0.0;
  const Eigen::VectorXd u_vec = flow.solver.solve(rhs);
  const std::vector<double> u(u_vec.data(), u_vec.data() + n);
  solve_poisson(flow.ops, source, unit_field_divergence(piece, u), result.distance_mm);
  for (std::size_t f = 0; f < piece.triangles.size(); ++f) {
    const Eigen::Vector3d g = face_gradient_of(piece, piece.triangles[f], result.distance_mm);
    result.face_gradient[f] =
        g.norm() > 0 ? Eigen::Vector3d(g.normalized()) : Eigen::Vector3d::Zero();
  }
  return result;
}

GeodesicHeatResult no_distances(const IndexedMesh& piece) {
  GeodesicHeatResult none;
  none.distance_mm.assign(piece.positions.size(), 0.0);
  none.face_gradient.assign(piece.triangles.size(), Eigen::Vector3d::Zero());
  return none;
}

}  // namespace

GeodesicHeatResult geodesic_distance_from_border(const IndexedMesh& piece,
                                                 const GeodesicHeatOptions& options) {
  HeatFlow flow;
  flow.ops = build_shell_operators(piece);
  if (flow.ops.border_vertex_count == 0 || piece.positions.empty()) return no_distances(piece);
  factorise_heat_flow(piece, options, flow);
  std::vector<double> heat_weight = flow.ops.vertex_area_mm2;
  GeodesicHeatResult result =
      distance_from_sources(piece, flow, flow.ops.border_vertex, heat_weight);
  result.has_border = true;
  return result;
}

struct GeodesicHeatSolver::Impl {
  HeatFlow flow;
  std::vector<double> heat_weight;  // a source's heat: its lumped area (never 0)
};

GeodesicHeatSolver::GeodesicHeatSolver(const IndexedMesh& mesh, const GeodesicHeatOptions& options)
    : mesh_(mesh), impl_(std::make_unique<Impl>()) {
  if (mesh.positions.empty() || mesh.triangles.empty())
    throw InvalidMesh("heat-method geodesics: the mesh has no faces");
  impl_->flow.ops = build_shell_operators(mesh);
  factorise_heat_flow(mesh, options, impl_->flow);
  impl_->heat_weight.resize(mesh.positions.size());
  for (std::size_t i = 0; i < mesh.positions.size(); ++i)
    impl_->heat_weight[i] = std::max(impl_->flow.ops.vertex_area_mm2[i], 1e-12);
}

GeodesicHeatSolver::~GeodesicHeatSolver() = default;

GeodesicHeatResult GeodesicHeatSolver::distance_from_vertices(
    const std::vector<std::uint32_t>& sources) const {
  const std::size_t n = mesh_.positions.size();
  std::vector<char> source(n, 0);
  for (std::uint32_t v : sources) {
    if (v >= n)
      throw UsageError("geodesic source vertex " + std::to_string(v) + " is beyond the mesh's " +
                       std::to_string(n) + " vertices");
    source[v] = 1;
  }
  if (sources.empty()) return no_distances(mesh_);
  return distance_from_sources(mesh_, impl_->flow, source, impl_->heat_weight);
}

}  // namespace flexcast
