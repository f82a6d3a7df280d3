#include "planner/moldgen/lean_mesh.h"

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
// QuadricT needs the vector traits the mesh headers bring.
#include <OpenMesh/Core/Geometry/QuadricT.hh>
#include <OpenMesh/Tools/Decimater/DecimaterT.hh>
#include <OpenMesh/Tools/Decimater/ModAspectRatioT.hh>
#include <OpenMesh/Tools/Decimater/ModBaseT.hh>
#include <OpenMesh/Tools/Decimater/ModHausdorffT.hh>
#include <OpenMesh/Tools/Decimater/ModNormalFlippingT.hh>

#include <array>
#include <chrono>
#include <cmath>
#include <string>

#include "planner/errors.h"
#include "planner/mesh/decimation_mesh.h"
#include "planner/moldgen/mold_geometry.h"

namespace flexcast {
namespace {

using Mesh = DecimationMesh;
using Quadric = OpenMesh::Geometry::QuadricT<double>;

/// Priority by area-weighted error quadrics (Garland and Heckbert, collapsing into the kept
/// vertex); illegal when the quadric over the area it stands for, the mean squared distance of
/// that surface from the kept vertex's planes, exceeds the vertex's bound squared, or when the
/// error carried by the vertex that goes (how far the full surface it stood for may lie from its
/// faces) plus its own distance from the new faces exceeds the bound.
class ModBoundedQuadric : public OpenMesh::Decimater::ModBaseT<Mesh> {
 public:
  using Handle = OpenMesh::Decimater::ModHandleT<ModBoundedQuadric>;
  using Base = OpenMesh::Decimater::ModBaseT<Mesh>;
  using CollapseInfo = Base::CollapseInfo;
  DECIMATER_MODNAME(BoundedQuadric)

  explicit ModBoundedQuadric(Mesh& mesh) : Base(mesh, false) {
    mesh.add_property(quadric_);
    mesh.add_property(area_);
    mesh.add_property(bound2_);
    mesh.add_property(carried_);
  }
  ~ModBoundedQuadric() override {
    Base::mesh().remove_property(quadric_);
    Base::mesh().remove_property(area_);
    Base::mesh().remove_property(bound2_);
    Base::mesh().remove_property(carried_);
  }

  /// Squared error bound of every vertex (mm²), by vertex index.
  void set_bounds(const std::vector<double>& bound2_mm2) { bounds_ = bound2_mm2; }

  void initialize() override {
    Mesh& m = Base::mesh();
    for (const auto v : m.vertices()) {
      m.property(quadric_, v).clear();
      m.property(area_, v) = 0;
      m.property(bound2_, v) = bounds_.at(static_cast<std::size_t>(v.idx()));
      m.property(carried_, v) = 0;
    }
    for (const auto f : m.faces()) {
      auto fv = m.cfv_iter(f);
      const auto v0 = *fv, v1 = *++fv, v2 = *++fv;
      OpenMesh::Vec3d n = (m.point(v1) - m.point(v0)) % (m.point(v2) - m.point(v0));
      const double twice_area = n.norm();
      if (!(twice_area > 0)) continue;
      n /= twice_area;
      Quadric q(n[0], n[1], n[2], -(m.point(v0) | n));
      q *= 0.5 * twice_area / 3;
      for (const auto v : {v0, v1, v2})
        m.property(quadric_, v) += q, m.property(area_, v) += twice_area / 6;
    }
  }

  float collapse_priority(const CollapseInfo& ci) override {
    const Mesh& m = Base::mesh();
    Quadric q = m.property(quadric_, ci.v0);
    q += m.property(quadric_, ci.v1);
    const double area = m.property(area_, ci.v0) + m.property(area_, ci.v1);
    const double bound2 = std::min(m.property(bound2_, ci.v0), m.property(bound2_, ci.v1));
    const double error = q(ci.p1);
    if (!(area > 0) || error > bound2 * area) return Base::ILLEGAL_COLLAPSE;
    const double carried = m.property(carried_, ci.v0) + distance_to_new_faces(ci);
    if (carried * carried > bound2) return Base::ILLEGAL_COLLAPSE;
    return static_cast<float>(error);
  }

  void preprocess_collapse(const CollapseInfo& ci) override { pending_ = m_carried(ci); }

  void postprocess_collapse(const CollapseInfo& ci) override {
    Mesh& m = Base::mesh();
    m.property(quadric_, ci.v1) += m.property(quadric_, ci.v0);
    m.property(area_, ci.v1) += m.property(area_, ci.v0);
    m.property(bound2_, ci.v1) = std::min(m.property(bound2_, ci.v1), m.property(bound2_, ci.v0));
    m.property(carried_, ci.v1) = std::max(m.property(carried_, ci.v1), pending_);
  }

 private:
  double m_carried(const CollapseInfo& ci) {
    return Base::mesh().property(carried_, ci.v0) + distance_to_new_faces(ci);
  }

  // Distance from v0's position to the faces around it once v0 stands at v1 (all but fl, fr).
  double distance_to_new_faces(const CollapseInfo& ci) {
    const Mesh& m = Base::mesh();
    double best = 1e300;
    for (auto f = m.cvf_iter(ci.v0); f.is_valid(); ++f) {
      if (*f == ci.fl || *f == ci.fr) continue;
      std::array<Eigen::Vector3d, 3> c;
      int k = 0;
      for (auto v = m.cfv_iter(*f); v.is_valid(); ++v, ++k) {
        const Mesh::Point& p = *v == ci.v0 ? ci.p1 : m.point(*v);
        c[k] = Eigen::Vector3d(p[0], p[1], p[2]);
      }
      Eigen::Vector3d w;
      const Eigen::Vector3d p0(ci.p0[0], ci.p0[1], ci.p0[2]);
      best =
          std::min(best, (p0 - mold_detail::closest_on_triangle(p0, c[0], c[1], c[2], &w)).norm());
    }
    return best;
  }

  OpenMesh::VPropHandleT<Quadric> quadric_;
  OpenMesh::VPropHandleT<double> area_, bound2_, carried_;
  double pending_ = 0;
  std::vector<double> bounds_;
};

Mesh to_openmesh(const IndexedMesh& mesh) {
  Mesh m;
  m.reserve(mesh.positions.size(), 3 * mesh.triangles.size() / 2, mesh.triangles.size());
  for (const Eigen::Vector3d& p : mesh.positions) m.add_vertex(Mesh::Point(p.x(), p.y(), p.z()));
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
    const Triangle& t = mesh.triangles[f];
    const auto h = m.add_face(m.vertex_handle(t[0]), m.vertex_handle(t[1]), m.vertex_handle(t[2]));
    if (!h.is_valid())
      throw InvalidMesh("lean mesh: face " + std::to_string(f) + " (" + std::to_string(t[0]) +
                        ", " + std::to_string(t[1]) + ", " + std::to_string(t[2]) +
                        ") makes the mold mesh non-manifold; write it with --mesh-error-mm 0");
  }
  return m;
}

IndexedMesh from_openmesh(Mesh& m) {
  m.garbage_collection();
  IndexedMesh out;
  out.positions.reserve(m.n_vertices());
  for (const auto v : m.vertices())
    out.positions.emplace_back(m.point(v)[0], m.point(v)[1], m.point(v)[2]);
  out.triangles.reserve(m.n_faces());
  for (const auto f : m.faces()) {
    auto fv = m.cfv_iter(f);
    const auto a = static_cast<std::uint32_t>((*fv).idx()),
               b = static_cast<std::uint32_t>((*++fv).idx()),
               c = static_cast<std::uint32_t>((*++fv).idx());
    out.triangles.push_back({a, b, c});
  }
  return out;
}

}  // namespace

LeanMeshResult make_lean_mesh(const IndexedMesh& mesh_mm, const std::vector<char>& fine,
                              const LeanMeshOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  if (!(options.max_error_mm >= 0))
    throw UsageError(
        "the mold mesh error bound must be 0 (no decimation) or more millimetres, got " +
        std::to_string(options.max_error_mm));
  if (!fine.empty() && fine.size() != mesh_mm.positions.size())
    throw UsageError("lean mesh: " + std::to_string(fine.size()) + " fine-vertex flags for " +
                     std::to_string(mesh_mm.positions.size()) + " vertices");
  LeanMeshResult result;
  result.faces_before = mesh_mm.triangles.size();
  if (options.max_error_mm == 0 || mesh_mm.triangles.empty()) {
    result.mesh = mesh_mm;
    return result;
  }
  Mesh m = to_openmesh(mesh_mm);
  m.request_face_normals();
  m.update_face_normals();
  std::vector<double> bound2(mesh_mm.positions.size());
  const double coarse = options.max_error_mm,
               detail = options.fine_error_fraction * options.max_error_mm;
  for (std::size_t v = 0; v < bound2.size(); ++v)
    bound2[v] = std::pow(!fine.empty() && fine[v] ? detail : coarse, 2);

  OpenMesh::Decimater::DecimaterT<Mesh> decimater(m);
  ModBoundedQuadric::Handle quadric;
  OpenMesh::Decimater::ModNormalFlippingT<Mesh>::Handle flipping;
  OpenMesh::Decimater::ModAspectRatioT<Mesh>::Handle aspect;
  OpenMesh::Decimater::ModHausdorffT<Mesh>::Handle hausdorff;
  decimater.add(quadric);
  decimater.add(hausdorff);
  decimater.module(hausdorff).set_tolerance(options.max_error_mm);
  decimater.add(flipping);
  decimater.add(aspect);
  decimater.module(quadric).set_bounds(bound2);
  decimater.module(flipping).set_max_normal_deviation(options.max_normal_turn_deg);
  decimater.module(aspect).set_aspect_ratio(static_cast<float>(options.max_aspect_ratio));
  decimater.module(aspect).set_binary(true);
  if (!decimater.initialize())
    throw SolverFailed("lean mesh: OpenMesh's decimater did not initialise");
  decimater.decimate(0);
  result.mesh = from_openmesh(m);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace flexcast
