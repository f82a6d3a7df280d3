#pragma once
// The planner's halfedge mesh for algorithms that walk adjacency (patch layout, remeshing,
// geodesics). OpenMesh is behind it and never appears in this header (CONVENTIONS.md: one
// adapter owns the library types). Built only from a manifold IndexedMesh.

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "planner/mesh/indexed_mesh.h"

namespace flexcast {

/// Manifold triangle mesh with adjacency; indices match the IndexedMesh it was built from.
class SurfaceMesh {
 public:
  /// Builds from `mesh`; InvalidMesh naming the face if a face cannot join (non-manifold).
  explicit SurfaceMesh(const IndexedMesh& mesh);
  ~SurfaceMesh();
  SurfaceMesh(SurfaceMesh&&) noexcept;
  SurfaceMesh& operator=(SurfaceMesh&&) noexcept;

  /// Number of vertices.
  std::size_t vertex_count() const;
  /// Number of faces.
  std::size_t face_count() const;
  /// Number of undirected edges.
  std::size_t edge_count() const;
  /// Position of vertex `v`.
  Eigen::Vector3d position(std::uint32_t v) const;
  /// Vertices adjacent to `v`, in rotational order.
  std::vector<std::uint32_t> vertex_neighbours(std::uint32_t v) const;
  /// Faces sharing an edge with face `f` (up to three; fewer on the boundary).
  std::vector<std::uint32_t> face_neighbours(std::uint32_t f) const;
  /// The three vertices of face `f`, counter-clockwise.
  Triangle face_vertices(std::uint32_t f) const;
  /// True if `v` lies on a boundary.
  bool is_boundary_vertex(std::uint32_t v) const;
  /// Unit area-weighted normal of vertex `v`.
  Eigen::Vector3d vertex_normal(std::uint32_t v) const;
  /// Back to plain arrays.
  IndexedMesh to_indexed() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace flexcast
