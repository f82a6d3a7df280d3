#pragma once
// Discrete differential operators of a triangle mesh used by the thin-shell simulation and the
// heat-method geodesics: lumped vertex areas, the cotangent Laplacian and the border.

#include <Eigen/Sparse>
#include <vector>

#include "planner/mesh/indexed_mesh.h"

namespace flexcast {

/// Operators of one mesh, all at its current (rest) positions.
struct ShellOperators {
  std::vector<double> vertex_area_mm2;    ///< barycentric lumped area of every vertex
  Eigen::SparseMatrix<double> laplacian;  ///< positive semidefinite cotangent Laplacian (weak form)
  std::vector<char> border_vertex;        ///< 1 for vertices on a boundary edge
  std::size_t border_vertex_count = 0;    ///< number of border vertices
  double mean_edge_mm = 0;                ///< mean edge length
};

/// Builds the operators; cotangents are clamped to ±1e3 so needles stay finite.
ShellOperators build_shell_operators(const IndexedMesh& mesh);

/// Cotangent of the angle between `a` and `b`, clamped to ±1e3.
double clamped_cotangent(const Eigen::Vector3d& a, const Eigen::Vector3d& b);

}  // namespace flexcast
