#pragma once
// The two initial partitions of PatchGen: Variational Shape Approximation with the normal-based
// L2,1 metric (Cohen-Steiner, Alliez, Desbrun 2004) and a geodesic Voronoi partition with Lloyd
// relaxation (Lévy 2014's centroidal Voronoi idea on the dual graph). Both label every face.

#include <cstdint>
#include <vector>

#include "planner/mesh/indexed_mesh.h"
#include "planner/patchgen/face_graph.h"

namespace flexcast {

/// Options of both partitions.
struct SurfacePartitionOptions {
  std::size_t regions = 64;  ///< wanted number of regions (seeds)
  int iterations = 12;       ///< VSA fit/partition rounds, or Lloyd relaxation rounds
};

/// A labelling of the faces.
struct SurfacePartition {
  std::vector<std::int32_t> region_of_face;  ///< region label of every face, 0..regions-1
  std::size_t regions = 0;                   ///< number of labels used
  double distortion = 0;  ///< VSA: total L2,1 error; Voronoi: Σ area·distance²
};

/// VSA with normal proxies: regions grown from seeds by the L2,1 error area·|n − N|².
SurfacePartition partition_vsa(const IndexedMesh& mesh, const FaceGraph& graph,
                               const SurfacePartitionOptions& options = {});

/// Geodesic Voronoi regions around seeds moved to their region's centroid `iterations` times.
SurfacePartition partition_voronoi(const IndexedMesh& mesh, const FaceGraph& graph,
                                   const SurfacePartitionOptions& options = {});

}  // namespace flexcast
