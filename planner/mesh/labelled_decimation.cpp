#include "planner/mesh/labelled_decimation.h"

#include <OpenMesh/Tools/Decimater/DecimaterT.hh>
#include <OpenMesh/Tools/Decimater/ModAspectRatioT.hh>
#include <OpenMesh/Tools/Decimater/ModBaseT.hh>
#include <OpenMesh/Tools/Decimater/ModEdgeLengthT.hh>
#include <OpenMesh/Tools/Decimater/ModNormalFlippingT.hh>

#include <algorithm>
#include <array>
#include <map>
#include <string>

#include "planner/errors.h"
#include "planner/mesh/decimation_mesh.h"

namespace flexcast {
namespace {

using Mesh = DecimationMesh;

/// Small sorted set of labels (a vertex touches a handful of regions).
using LabelSet = std::vector<std::int32_t>;

/// Binary decimater module: refuses every collapse that would change a vertex's label set, but
/// the merge of two junctions along a border edge when merging is on.
class ModKeepLabels : public OpenMesh::Decimater::ModBaseT<Mesh> {
 public:
  using Handle = OpenMesh::Decimater::ModHandleT<ModKeepLabels>;
  using Base = OpenMesh::Decimater::ModBaseT<Mesh>;
  using CollapseInfo = Base::CollapseInfo;
  DECIMATER_MODNAME(KeepLabels)

  explicit ModKeepLabels(Mesh& mesh) : Base(mesh, true) {}

  /// The face labels and the live number of faces of every label (kept up to date here).
  void set_labels(OpenMesh::FPropHandleT<std::int32_t> label,
                  std::map<std::int32_t, std::size_t>* count) {
    label_ = label;
    count_ = count;
  }

  /// Lets two junctions joined by one border edge merge, recording (source of the junction that
  /// goes, source of the one it joins) in `merged`.
  void merge_junctions(OpenMesh::VPropHandleT<std::uint32_t> source,
                       std::vector<std::array<std::uint32_t, 2>>* merged) {
    source_ = source;
    merged_ = merged;
  }

  float collapse_priority(const CollapseInfo& ci) override {
    const Mesh& m = mesh_();
    if (!ci.fl.is_valid() || !ci.fr.is_valid()) return ILLEGAL_COLLAPSE;  // closed meshes only
    const std::int32_t left = m.property(label_, ci.fl), right = m.property(label_, ci.fr);
    if (left == right ? (*count_)[left] < 4 : (*count_)[left] < 3 || (*count_)[right] < 3)
      return ILLEGAL_COLLAPSE;
    const LabelSet around_v0 = labels_around(ci.v0);
    if (around_v0.size() >= 3) {
      // A junction stays put, unless merging is on and it joins the next junction along a border
      // edge without pinching any region at the merged point.
      if (!merged_ || left == right || labels_around(ci.v1).size() < 3 ||
          !one_run_per_label_after(ci))
        return ILLEGAL_COLLAPSE;
      return same_labels_at_the_wing_vertices(ci) ? LEGAL_COLLAPSE : ILLEGAL_COLLAPSE;
    }
    if (around_v0.size() == 2) {
      // v0 slides along its border only: the collapsed edge is on it and v0 has exactly two
      // border edges (not a point where the border touches itself).
      if (left == right || border_edges_at(ci.v0) != 2) return ILLEGAL_COLLAPSE;
    }
    // After the collapse v1 inherits v0's faces but fl and fr; vl and vr lose fl and fr.
    LabelSet v1_after = labels_around(ci.v1, ci.fl, ci.fr);
    for (std::int32_t l : labels_around(ci.v0, ci.fl, ci.fr)) insert(v1_after, l);
    if (v1_after != labels_around(ci.v1)) return ILLEGAL_COLLAPSE;
    return same_labels_at_the_wing_vertices(ci) ? LEGAL_COLLAPSE : ILLEGAL_COLLAPSE;
  }

  void preprocess_collapse(const CollapseInfo& ci) override {
    const Mesh& m = mesh_();
    if (merged_ && labels_around(ci.v0).size() >= 3)
      merged_->push_back({m.property(source_, ci.v0), m.property(source_, ci.v1)});
    --(*count_)[m.property(label_, ci.fl)];
    --(*count_)[m.property(label_, ci.fr)];
  }

 private:
  static void insert(LabelSet& set, std::int32_t l) {
    const auto it = std::lower_bound(set.begin(), set.end(), l);
    if (it == set.end() || *it != l) set.insert(it, l);
  }

  // vl and vr lose fl and fr; their label sets must not change.
  bool same_labels_at_the_wing_vertices(const CollapseInfo& ci) const {
    return labels_around(ci.vl, ci.fl, ci.fl) == labels_around(ci.vl) &&
           labels_around(ci.vr, ci.fr, ci.fr) == labels_around(ci.vr);
  }

  // Around the vertex v0 and v1 become, every label must fill one run of consecutive faces (a
  // label with two runs would pinch its region at that point). Runs are counted as faces minus
  // the fan edges with that label on both sides; the fan edges towards vl and vr get the faces
  // across v0's and v1's edges to them as neighbours, because fl and fr vanish.
  bool one_run_per_label_after(const CollapseInfo& ci) const {
    const Mesh& m = mesh_();
    std::map<std::int32_t, int> faces, joins;
    for (const auto v : {ci.v0, ci.v1})
      for (auto f = m.cvf_iter(v); f.is_valid(); ++f)
        if (*f != ci.fl && *f != ci.fr) ++faces[m.property(label_, *f)];
    auto other_face = [&](Mesh::HalfedgeHandle h, Mesh::FaceHandle gone) {
      const auto f = m.face_handle(h);
      return f == gone ? m.opposite_face_handle(h) : f;
    };
    for (const auto v : {ci.v0, ci.v1}) {
      const auto partner = v == ci.v0 ? ci.v1 : ci.v0;
      for (auto h = m.cvoh_iter(v); h.is_valid(); ++h) {
        const auto to = m.to_vertex_handle(*h);
        if (to == partner) continue;
        Mesh::FaceHandle a = m.face_handle(*h), b = m.opposite_face_handle(*h);
        if (to == ci.vl || to == ci.vr) {
          if (v == ci.v0) continue;  // the edge to a wing vertex merges with v1's; counted there
          const auto gone = to == ci.vl ? ci.fl : ci.fr;
          a = other_face(*h, gone);
          b = other_face(m.find_halfedge(ci.v0, to), gone);
        }
        if (m.property(label_, a) == m.property(label_, b)) ++joins[m.property(label_, a)];
      }
    }
    for (const auto& [l, n] : faces)
      if (n - joins[l] != 1) return false;
    return true;
  }

  LabelSet labels_around(Mesh::VertexHandle v, Mesh::FaceHandle skip_a = Mesh::FaceHandle(),
                         Mesh::FaceHandle skip_b = Mesh::FaceHandle()) const {
    const Mesh& m = mesh_();
    LabelSet out;
    for (auto f = m.cvf_iter(v); f.is_valid(); ++f)
      if (*f != skip_a && *f != skip_b) insert(out, m.property(label_, *f));
    return out;
  }

  int border_edges_at(Mesh::VertexHandle v) const {
    const Mesh& m = mesh_();
    int n = 0;
    for (auto h = m.cvoh_iter(v); h.is_valid(); ++h) {
      const auto f = m.face_handle(*h), g = m.opposite_face_handle(*h);
      if (f.is_valid() && g.is_valid() && m.property(label_, f) != m.property(label_, g)) ++n;
    }
    return n;
  }

  // ModBaseT::mesh() is not const; the queries here only read.
  const Mesh& mesh_() const { return const_cast<ModKeepLabels*>(this)->Base::mesh(); }

  OpenMesh::FPropHandleT<std::int32_t> label_;
  std::map<std::int32_t, std::size_t>* count_ = nullptr;
  OpenMesh::VPropHandleT<std::uint32_t> source_;
  std::vector<std::array<std::uint32_t, 2>>* merged_ = nullptr;  // null: junctions stay put
};

}  // namespace

LabelledDecimation decimate_keeping_labels(const IndexedMesh& mesh,
                                           const std::vector<std::int32_t>& labels,
                                           std::size_t target_faces, double min_edge,
                                           bool merge_junctions) {
  if (labels.size() != mesh.triangles.size())
    throw InvalidMesh("decimation: " + std::to_string(labels.size()) + " labels for " +
                      std::to_string(mesh.triangles.size()) + " faces");
  Mesh m;
  OpenMesh::FPropHandleT<std::int32_t> label;
  OpenMesh::VPropHandleT<std::uint32_t> source;
  m.add_property(label);
  m.add_property(source);
  for (std::uint32_t v = 0; v < mesh.positions.size(); ++v) {
    const Eigen::Vector3d& p = mesh.positions[v];
    m.property(source, m.add_vertex({p.x(), p.y(), p.z()})) = v;
  }
  std::map<std::int32_t, std::size_t> count;
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
    const Triangle& t = mesh.triangles[f];
    const auto h = m.add_face(m.vertex_handle(t[0]), m.vertex_handle(t[1]), m.vertex_handle(t[2]));
    if (!h.is_valid())
      throw InvalidMesh("decimation: face " + std::to_string(f) + " cannot join (non-manifold)");
    m.property(label, h) = labels[f];
    ++count[labels[f]];
  }
  m.update_face_normals();

  // Shortest edge first keeps the coarse triangles about uniform (the seed remeshes uniformly for
  // the simulation); no collapse may make a triangle thinner than 1:5 or flip a normal by 45°.
  OpenMesh::Decimater::DecimaterT<Mesh> decimater(m);
  OpenMesh::Decimater::ModEdgeLengthT<Mesh>::Handle length;
  OpenMesh::Decimater::ModAspectRatioT<Mesh>::Handle aspect;
  OpenMesh::Decimater::ModNormalFlippingT<Mesh>::Handle flipping;
  ModKeepLabels::Handle keep;
  decimater.add(length);
  decimater.add(aspect);
  decimater.add(flipping);
  decimater.add(keep);
  decimater.module(length).set_binary(false);
  if (min_edge > 0) decimater.module(length).set_edge_length(min_edge);
  decimater.module(aspect).set_binary(true);
  decimater.module(aspect).set_aspect_ratio(5.0);
  decimater.module(flipping).set_max_normal_deviation(45.0);
  decimater.module(keep).set_labels(label, &count);
  LabelledDecimation out;
  if (merge_junctions) decimater.module(keep).merge_junctions(source, &out.merged_junctions);
  if (!decimater.initialize()) throw InvalidMesh("decimation: the decimater could not start");
  if (target_faces < m.n_faces()) decimater.decimate_to_faces(0, target_faces);
  m.garbage_collection();

  out.mesh.positions.reserve(m.n_vertices());
  out.source_vertex.reserve(m.n_vertices());
  for (const auto v : m.vertices()) {
    const auto& p = m.point(v);
    out.mesh.positions.emplace_back(p[0], p[1], p[2]);
    out.source_vertex.push_back(m.property(source, v));
  }
  out.mesh.triangles.reserve(m.n_faces());
  out.labels.reserve(m.n_faces());
  for (const auto f : m.faces()) {
    Triangle t{};
    int k = 0;
    for (auto v = m.cfv_ccwiter(f); v.is_valid() && k < 3; ++v)
      t[k++] = static_cast<std::uint32_t>(v->idx());
    out.mesh.triangles.push_back(t);
    out.labels.push_back(m.property(label, f));
  }
  return out;
}

}  // namespace flexcast
