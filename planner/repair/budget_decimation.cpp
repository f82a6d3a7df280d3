#include "planner/repair/budget_decimation.h"

#include <OpenMesh/Tools/Decimater/DecimaterT.hh>
#include <OpenMesh/Tools/Decimater/ModAspectRatioT.hh>
#include <OpenMesh/Tools/Decimater/ModNormalFlippingT.hh>
#include <OpenMesh/Tools/Decimater/ModQuadricT.hh>

#include "planner/repair/collapse_mesh.h"

namespace flexcast::repair {
namespace {

using Mesh = CollapseMesh;

bool load(const IndexedMesh& in, Mesh& m) {
  for (const Eigen::Vector3d& p : in.positions) m.add_vertex({p.x(), p.y(), p.z()});
  for (const Triangle& t : in.triangles)
    if (!m.add_face(m.vertex_handle(t[0]), m.vertex_handle(t[1]), m.vertex_handle(t[2])).is_valid())
      return false;
  return true;
}

BudgetDecimation store(const Mesh& m, OpenMesh::VPropHandleT<std::uint32_t> source) {
  BudgetDecimation result;
  IndexedMesh& out = result.mesh;
  for (auto v : m.vertices()) {
    const auto& p = m.point(v);
    out.positions.emplace_back(p[0], p[1], p[2]);
    result.source_vertex.push_back(m.property(source, v));
  }
  for (auto f : m.faces()) {
    Triangle t{};
    int k = 0;
    for (auto v : m.fv_range(f)) t[k++] = static_cast<std::uint32_t>(v.idx());
    out.triangles.push_back(t);
  }
  return result;
}

BudgetDecimation unchanged(const IndexedMesh& mesh) {
  BudgetDecimation result{mesh, std::vector<std::uint32_t>(mesh.positions.size())};
  for (std::uint32_t v = 0; v < result.source_vertex.size(); ++v) result.source_vertex[v] = v;
  return result;
}

}  // namespace

BudgetDecimation decimate_within_tolerance(const IndexedMesh& mesh_mm,
                                           const BudgetDecimationOptions& options) {
  if (mesh_mm.triangles.size() <= options.target_faces) return unchanged(mesh_mm);
  Mesh m;
  if (!load(mesh_mm, m)) return unchanged(mesh_mm);
  OpenMesh::VPropHandleT<std::uint32_t> source;
  m.add_property(source);
  for (auto v : m.vertices()) m.property(source, v) = static_cast<std::uint32_t>(v.idx());
  m.update_face_normals();
  OpenMesh::Decimater::DecimaterT<Mesh> decimater(m);
  OpenMesh::Decimater::ModQuadricT<Mesh>::Handle quadric;
  OpenMesh::Decimater::ModNormalFlippingT<Mesh>::Handle normals;
  OpenMesh::Decimater::ModAspectRatioT<Mesh>::Handle aspect;
  decimater.add(quadric);
  decimater.add(normals);
  decimater.add(aspect);
  // The quadric sums squared distances to the planes of the faces merged so far: under
  // tolerance^2 no merged plane is farther than the tolerance from the kept vertex.
  decimater.module(quadric).set_max_err(options.tolerance_mm * options.tolerance_mm, false);
  decimater.module(normals).set_max_normal_deviation(options.max_normal_turn_deg);
  decimater.module(aspect).set_aspect_ratio(static_cast<float>(options.max_aspect_ratio));
  decimater.module(aspect).set_binary(true);
  if (!decimater.initialize()) return unchanged(mesh_mm);
  decimater.decimate_to_faces(0, options.target_faces);
  m.garbage_collection();
  return store(m, source);
}

}  // namespace flexcast::repair
