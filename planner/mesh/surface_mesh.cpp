#include "planner/mesh/surface_mesh.h"

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include "planner/errors.h"

namespace flexcast {

struct SurfaceMesh::Impl {
  struct Traits : OpenMesh::DefaultTraits {
    typedef OpenMesh::Vec3d Point;
    typedef OpenMesh::Vec3d Normal;
  };
  OpenMesh::TriMesh_ArrayKernelT<Traits> mesh;
};

SurfaceMesh::SurfaceMesh(const IndexedMesh& mesh) : impl_(std::make_unique<Impl>()) {
  auto& m = impl_->mesh;
  m.reserve(mesh.positions.size(), mesh.triangles.size() * 3 / 2, mesh.triangles.size());
  for (const Eigen::Vector3d& p : mesh.positions) m.add_vertex({p.x(), p.y(), p.z()});
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
    const Triangle& t = mesh.triangles[f];
    if (t[0] >= mesh.positions.size() || t[1] >= mesh.positions.size() ||
        t[2] >= mesh.positions.size())
      throw InvalidMesh("face " + std::to_string(f) + " uses a vertex index out of range");
    const auto h = m.add_face(m.vertex_handle(t[0]), m.vertex_handle(t[1]), m.vertex_handle(t[2]));
    if (!h.is_valid())
      throw InvalidMesh(
          "face " + std::to_string(f) +
          " cannot join the mesh (non-manifold edge or vertex, or flipped); run flexmold check");
  }
}

SurfaceMesh::~SurfaceMesh() = default;
SurfaceMesh::SurfaceMesh(SurfaceMesh&&) noexcept = default;
SurfaceMesh& SurfaceMesh::operator=(SurfaceMesh&&) noexcept = default;

std::size_t SurfaceMesh::vertex_count() const {
  return impl_->mesh.n_vertices();
}
std::size_t SurfaceMesh::face_count() const {
  return impl_->mesh.n_faces();
}
std::size_t SurfaceMesh::edge_count() const {
  return impl_->mesh.n_edges();
}

Eigen::Vector3d SurfaceMesh::position(std::uint32_t v) const {
  const auto& p = impl_->mesh.point(impl_->mesh.vertex_handle(v));
  return {p[0], p[1], p[2]};
}

std::vector<std::uint32_t> SurfaceMesh::vertex_neighbours(std::uint32_t v) const {
  std::vector<std::uint32_t> out;
  const auto& m = impl_->mesh;
  for (auto it = m.cvv_ccwiter(m.vertex_handle(v)); it.is_valid(); ++it) out.push_back(it->idx());
  return out;
}

std::vector<std::uint32_t> SurfaceMesh::face_neighbours(std::uint32_t f) const {
  std::vector<std::uint32_t> out;
  const auto& m = impl_->mesh;
  for (auto it = m.cff_iter(m.face_handle(f)); it.is_valid(); ++it) out.push_back(it->idx());
  return out;
}

Triangle SurfaceMesh::face_vertices(std::uint32_t f) const {
  Triangle t{};
  const auto& m = impl_->mesh;
  int k = 0;
  for (auto it = m.cfv_ccwiter(m.face_handle(f)); it.is_valid() && k < 3; ++it) t[k++] = it->idx();
  return t;
}

bool SurfaceMesh::is_boundary_vertex(std::uint32_t v) const {
  return impl_->mesh.is_boundary(impl_->mesh.vertex_handle(v));
}

Eigen::Vector3d SurfaceMesh::vertex_normal(std::uint32_t v) const {
  const auto& m = impl_->mesh;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (auto it = m.cvf_iter(m.vertex_handle(v)); it.is_valid(); ++it) {
    const Triangle t = face_vertices(it->idx());
    sum += (position(t[1]) - position(t[0])).cross(position(t[2]) - position(t[0]));
  }
  const double n = sum.norm();
  return n > 0 ? Eigen::Vector3d(sum / n) : sum;
}

IndexedMesh SurfaceMesh::to_indexed() const {
  IndexedMesh out;
  out.positions.reserve(vertex_count());
  for (std::uint32_t v = 0; v < vertex_count(); ++v) out.positions.push_back(position(v));
  out.triangles.reserve(face_count());
  for (std::uint32_t f = 0; f < face_count(); ++f) out.triangles.push_back(face_vertices(f));
  return out;
}

}  // namespace flexcast
