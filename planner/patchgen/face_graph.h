#pragma once
// The dual graph of a closed manifold triangle mesh as the patch layout algorithms need it: the
// neighbour across every edge, face normals, areas and centroids.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "planner/mesh/indexed_mesh.h"

namespace flexcast {

/// Faces of a manifold mesh with their neighbours across edges.
struct FaceGraph {
  /// neighbour[f][k]: the face across edge (t[k], t[k+1]) of face f, or -1 on a boundary.
  std::vector<std::array<std::int32_t, 3>> neighbour;
  std::vector<Eigen::Vector3d> normal;    ///< unit face normals
  std::vector<Eigen::Vector3d> centroid;  ///< face centroids, mm
  std::vector<double> area_mm2;           ///< face areas
};

/// Builds the dual graph; InvalidMesh naming the edge if more than two faces share it.
FaceGraph build_face_graph(const IndexedMesh& mesh);

/// Faces of `mesh` labelled `label` in `labels`, in increasing order.
std::vector<std::uint32_t> faces_labelled(const std::vector<std::int32_t>& labels,
                                          std::int32_t label);

/// True if the faces labelled `label` form a topological disk: edge-connected, Euler
/// characteristic 1 and a single fan of faces around every vertex.
bool is_topological_disk(const IndexedMesh& mesh, const FaceGraph& graph,
                         const std::vector<std::int32_t>& labels, std::int32_t label);

/// Same test for an explicit face list.
bool is_topological_disk(const IndexedMesh& mesh, const FaceGraph& graph,
                         const std::vector<std::uint32_t>& faces);

}  // namespace flexcast

namespace flexcast {

/// Geodesic distance on the dual graph (centroid-to-centroid steps) from a set of seed faces.
struct DualDistanceResult {
  std::vector<double> distance_mm;    ///< distance to the nearest seed (infinity if unreachable)
  std::vector<std::int32_t> nearest;  ///< index into the seed list of the nearest seed, or -1
};

/// Multi-source Dijkstra over the faces with `allowed[f]` true (all faces if `allowed` is empty).
DualDistanceResult dual_distance(const FaceGraph& graph, const std::vector<std::uint32_t>& seeds,
                                 const std::vector<char>& allowed = {});

/// `count` seed faces spread by farthest-point sampling (first seed: the lowest allowed index).
std::vector<std::uint32_t> farthest_face_seeds(const FaceGraph& graph, std::size_t count,
                                               const std::vector<char>& allowed = {});

}  // namespace flexcast
