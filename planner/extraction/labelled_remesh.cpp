#include "planner/extraction/labelled_remesh.h"

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numbers>
#include <string>

#include "planner/errors.h"

namespace flexcast {
namespace {

/// A border vertex moved onto its curve makes no corner sharper than this (a sliver's stretch is
/// noise in the simulation), unless the corner was sharper already.
constexpr double kBorderMoveAngleDeg = 20.0;

struct Traits : OpenMesh::DefaultTraits {
  typedef OpenMesh::Vec3d Point;
  typedef OpenMesh::Vec3d Normal;
};
using Mesh = OpenMesh::TriMesh_ArrayKernelT<Traits>;

Eigen::Vector3d eigen(const OpenMesh::Vec3d& p) {
  return {p[0], p[1], p[2]};
}
OpenMesh::Vec3d open_mesh(const Eigen::Vector3d& p) {
  return {p.x(), p.y(), p.z()};
}

/// The working surface: an OpenMesh mesh with a label per face and a source per vertex.
struct LabelledMesh {
  Mesh mesh;
  OpenMesh::FPropHandleT<std::int32_t> label;
  OpenMesh::VPropHandleT<std::int64_t> source;

  LabelledMesh(const IndexedMesh& m, const std::vector<std::int32_t>& labels,
               const std::vector<std::int64_t>& sources) {
    mesh.add_property(label);
    mesh.add_property(source);
    for (std::size_t v = 0; v < m.positions.size(); ++v)
      mesh.property(source, mesh.add_vertex(open_mesh(m.positions[v]))) = sources[v];
    for (std::size_t f = 0; f < m.triangles.size(); ++f) {
      const Triangle& t = m.triangles[f];
      const auto h = mesh.add_face(mesh.vertex_handle(t[0]), mesh.vertex_handle(t[1]),
                                   mesh.vertex_handle(t[2]));
      if (!h.is_valid())
        throw InvalidMesh("remeshing: face " + std::to_string(f) + " cannot join (non-manifold)");
      mesh.property(label, h) = labels[f];
    }
  }

  bool on_border(Mesh::EdgeHandle e) const {
    const auto h = mesh.halfedge_handle(e, 0);
    return mesh.property(label, mesh.face_handle(h)) !=
           mesh.property(label, mesh.opposite_face_handle(h));
  }

  /// True when every face around `v` has one label (the vertex may be relaxed).
  bool inside_one_label(Mesh::VertexHandle v) const {
    auto f = mesh.cvf_iter(v);
    const std::int32_t first = mesh.property(label, *f);
    for (; f.is_valid(); ++f)
      if (mesh.property(label, *f) != first) return false;
    return true;
  }

  LabelledRemesh to_remesh() const {
    LabelledRemesh out;
    for (const auto v : mesh.vertices()) {
      out.mesh.positions.push_back(eigen(mesh.point(v)));
      out.source_vertex.push_back(mesh.property(source, v));
    }
    for (const auto f : mesh.faces()) {
      Triangle t{};
      int k = 0;
      for (auto v = mesh.cfv_ccwiter(f); v.is_valid() && k < 3; ++v)
        t[k++] = static_cast<std::uint32_t>(v->idx());
      out.mesh.triangles.push_back(t);
      out.labels.push_back(mesh.property(label, f));
    }
    return out;
  }
};

Eigen::Vector3d triangle_normal(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                const Eigen::Vector3d& c) {
  return (b - a).cross(c - a);
}

// Splits every edge longer than `longest` at its midpoint, put back on the surface; a border edge
// splits into two border edges (the new faces keep the labels of the faces they came from).
void split_long_edges(LabelledMesh& lm, double longest, const SurfaceProjection& project) {
  Mesh& m = lm.mesh;
  for (bool split = true; split;) {
    split = false;
    const std::size_t edges = m.n_edges();
    for (std::size_t i = 0; i < edges; ++i) {
      const Mesh::EdgeHandle e = m.edge_handle(static_cast<int>(i));
      const auto h = m.halfedge_handle(e, 0);
      const Eigen::Vector3d a = eigen(m.point(m.from_vertex_handle(h))),
                            b = eigen(m.point(m.to_vertex_handle(h)));
      if ((a - b).norm() <= longest) continue;
      const auto v = m.add_vertex(open_mesh(project(0.5 * (a + b))));
      m.property(lm.source, v) = -1;
      m.split_copy(e, v);
      split = true;
    }
  }
}

// Flips edges inside one label towards valence 6 where no face normal turns by more than
// `max_turn_cos` (as a cosine) and no triangle degenerates.
void flip_to_valence_six(LabelledMesh& lm, double min_cos) {
  Mesh& m = lm.mesh;
  for (const auto e : m.edges()) {
    if (lm.on_border(e) || !m.is_flip_ok(e)) continue;
    const auto h = m.halfedge_handle(e, 0), o = m.halfedge_handle(e, 1);
    const auto a = m.from_vertex_handle(h), b = m.to_vertex_handle(h);
    const auto c = m.to_vertex_handle(m.next_halfedge_handle(h)),
               d = m.to_vertex_handle(m.next_halfedge_handle(o));
    const auto deviation = [&](int da, int db, int dc, int dd) {
      return std::abs(static_cast<int>(m.valence(a)) + da - 6) +
             std::abs(static_cast<int>(m.valence(b)) + db - 6) +
             std::abs(static_cast<int>(m.valence(c)) + dc - 6) +
             std::abs(static_cast<int>(m.valence(d)) + dd - 6);
    };
    if (deviation(-1, -1, 1, 1) >= deviation(0, 0, 0, 0)) continue;
    const Eigen::Vector3d pa = eigen(m.point(a)), pb = eigen(m.point(b)), pc = eigen(m.point(c)),
                          pd = eigen(m.point(d));
    const Eigen::Vector3d before =
        (triangle_normal(pa, pb, pc).normalized() + triangle_normal(pb, pa, pd).normalized())
            .normalized();
    const Eigen::Vector3d n1 = triangle_normal(pa, pd, pc), n2 = triangle_normal(pb, pc, pd);
    if (n1.norm() < 1e-12 || n2.norm() < 1e-12) continue;
    if (n1.normalized().dot(before) < min_cos || n2.normalized().dot(before) < min_cos) continue;
    m.flip(e);
  }
}

// Moves every vertex inside one label towards the centroid of its neighbours within its tangent
// plane, then back onto the surface. Border vertices and junctions stay where they are.
void relax_tangentially(LabelledMesh& lm, const SurfaceProjection& project) {
  Mesh& m = lm.mesh;
  std::vector<Eigen::Vector3d> moved(m.n_vertices());
  for (const auto v : m.vertices()) {
    const Eigen::Vector3d p = eigen(m.point(v));
    moved[static_cast<std::size_t>(v.idx())] = p;
    if (!lm.inside_one_label(v)) continue;
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero(), normal = Eigen::Vector3d::Zero();
    int n = 0;
    for (auto w = m.cvv_iter(v); w.is_valid(); ++w, ++n) centroid += eigen(m.point(*w));
    for (auto h = m.cvoh_iter(v); h.is_valid(); ++h) {
      const auto next = m.next_halfedge_handle(*h);
      normal += triangle_normal(p, eigen(m.point(m.to_vertex_handle(*h))),
                                eigen(m.point(m.to_vertex_handle(next))));
    }
    if (n == 0 || normal.norm() == 0) continue;
    normal.normalize();
    const Eigen::Vector3d step = centroid / n - p;
    moved[static_cast<std::size_t>(v.idx())] = project(p + step - normal.dot(step) * normal);
  }
  for (const auto v : m.vertices())
    m.set_point(v, open_mesh(moved[static_cast<std::size_t>(v.idx())]));
}

/// Cosine of the sharpest corner of a triangle (1 for a degenerate one).
double largest_corner_cos(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                          const Eigen::Vector3d& c) {
  const auto cos_at = [](const Eigen::Vector3d& p, const Eigen::Vector3d& q,
                         const Eigen::Vector3d& r) {
    const Eigen::Vector3d u = q - p, w = r - p;
    const double n = u.norm() * w.norm();
    return n > 0 ? u.dot(w) / n : 1.0;
  };
  return std::max({cos_at(a, b, c), cos_at(b, c, a), cos_at(c, a, b)});
}

/// True when moving `v` to `to` turns no face around it past `min_cos`, degenerates none and
/// makes none sharper than kBorderMoveAngleDeg (or than it was, if it was sharper already).
bool keeps_faces(const Mesh& m, Mesh::VertexHandle v, const Eigen::Vector3d& to, double min_cos) {
  const double sharpest_cos = std::cos(kBorderMoveAngleDeg * std::numbers::pi / 180);
  const Eigen::Vector3d from = eigen(m.point(v));
  for (auto h = m.cvoh_iter(v); h.is_valid(); ++h) {
    if (!m.face_handle(*h).is_valid()) continue;
    const Eigen::Vector3d a = eigen(m.point(m.to_vertex_handle(*h)));
    const Eigen::Vector3d b = eigen(m.point(m.to_vertex_handle(m.next_halfedge_handle(*h))));
    const Eigen::Vector3d before = triangle_normal(from, a, b), after = triangle_normal(to, a, b);
    if (after.norm() < 1e-12 * std::max(1.0, before.norm()) ||
        after.normalized().dot(before.normalized()) < min_cos)
      return false;
    if (largest_corner_cos(to, a, b) > std::max(sharpest_cos, largest_corner_cos(from, a, b)))
      return false;
  }
  return true;
}

// Moves every vertex on a border between exactly two labels onto that border's curve, one vertex
// at a time (so each move is checked against its neighbours as they are): the whole way where no
// face turns past `min_cos`, else half way, else not at all. Junctions stay where they are.
void move_borders_onto_curves(LabelledMesh& lm, const BorderProjection& border, double min_cos) {
  Mesh& m = lm.mesh;
  for (const auto v : m.vertices()) {
    std::int32_t a = -1, b = -1;
    bool two = true;
    for (auto f = m.cvf_iter(v); f.is_valid() && two; ++f) {
      const std::int32_t l = m.property(lm.label, *f);
      if (a < 0 || l == a)
        a = l;
      else if (b < 0 || l == b)
        b = l;
      else
        two = false;
    }
    if (!two || b < 0) continue;
    const Eigen::Vector3d p = eigen(m.point(v));
    const Eigen::Vector3d target = border(std::min(a, b), std::max(a, b), p);
    for (const Eigen::Vector3d& to : {target, Eigen::Vector3d(0.5 * (p + target))})
      if (keeps_faces(m, v, to, min_cos)) {
        m.set_point(v, open_mesh(to));
        break;
      }
  }
}

/// Sorted labels of the faces around `v`, leaving out `skip_a` and `skip_b`.
std::vector<std::int32_t> labels_around(const LabelledMesh& lm, Mesh::VertexHandle v,
                                        Mesh::FaceHandle skip_a = Mesh::FaceHandle(),
                                        Mesh::FaceHandle skip_b = Mesh::FaceHandle()) {
  std::vector<std::int32_t> out;
  for (auto f = lm.mesh.cvf_iter(v); f.is_valid(); ++f)
    if (*f != skip_a && *f != skip_b) out.push_back(lm.mesh.property(lm.label, *f));
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

int border_edges_at(const LabelledMesh& lm, Mesh::VertexHandle v) {
  int n = 0;
  for (auto e = lm.mesh.cve_iter(v); e.is_valid(); ++e) n += lm.on_border(*e);
  return n;
}

/// Why a collapse of v0 into v1 along `h` may be made: it keeps every label region as it was
/// (the rules of mesh/labelled_decimation.h), makes no edge longer than `longest` and turns no
/// face normal past `min_cos`.
class CollapseRule {
 public:
  CollapseRule(LabelledMesh& lm, double longest, double min_cos)
      : lm_(lm), longest_(longest), min_cos_(min_cos) {
    for (const auto f : lm.mesh.faces()) ++faces_of_label_[lm.mesh.property(lm.label, f)];
  }

  bool allowed(Mesh::HalfedgeHandle h) const {
    const Mesh& m = lm_.mesh;
    const auto v0 = m.from_vertex_handle(h), v1 = m.to_vertex_handle(h);
    const Mesh::FaceHandle fl = m.face_handle(h), fr = m.opposite_face_handle(h);
    const std::int32_t left = m.property(lm_.label, fl), right = m.property(lm_.label, fr);
    if (left == right ? faces_of_label_.at(left) < 4
                      : faces_of_label_.at(left) < 3 || faces_of_label_.at(right) < 3)
      return false;
    const std::vector<std::int32_t> around_v0 = labels_around(lm_, v0);
    if (around_v0.size() >= 3) return false;  // a junction stays put
    if (around_v0.size() == 2 && (left == right || border_edges_at(lm_, v0) != 2))
      return false;  // slides along its border only
    std::vector<std::int32_t> v1_after = labels_around(lm_, v1, fl, fr),
                              v0_rest = labels_around(lm_, v0, fl, fr);
    v1_after.insert(v1_after.end(), v0_rest.begin(), v0_rest.end());
    std::sort(v1_after.begin(), v1_after.end());
    v1_after.erase(std::unique(v1_after.begin(), v1_after.end()), v1_after.end());
    if (v1_after != labels_around(lm_, v1)) return false;
    const auto vl = m.to_vertex_handle(m.next_halfedge_handle(h));
    const auto vr = m.to_vertex_handle(m.next_halfedge_handle(m.opposite_halfedge_handle(h)));
    if (labels_around(lm_, vl, fl) != labels_around(lm_, vl) ||
        labels_around(lm_, vr, fr) != labels_around(lm_, vr))
      return false;
    if (!const_cast<Mesh&>(m).is_collapse_ok(h)) return false;
    return keeps_shape(h, fl, fr);
  }

  void collapse(Mesh::HalfedgeHandle h) {
    Mesh& m = lm_.mesh;
    --faces_of_label_[m.property(lm_.label, m.face_handle(h))];
    --faces_of_label_[m.property(lm_.label, m.opposite_face_handle(h))];
    m.collapse(h);
  }

 private:
  // No edge from v1 to v0's neighbours longer than `longest`, no face of v0 turned or degenerate.
  bool keeps_shape(Mesh::HalfedgeHandle h, Mesh::FaceHandle fl, Mesh::FaceHandle fr) const {
    const Mesh& m = lm_.mesh;
    const auto v0 = m.from_vertex_handle(h), v1 = m.to_vertex_handle(h);
    const Eigen::Vector3d p0 = eigen(m.point(v0)), p1 = eigen(m.point(v1));
    for (auto w = m.cvv_iter(v0); w.is_valid(); ++w)
      if (*w != v1 && (eigen(m.point(*w)) - p1).norm() > longest_) return false;
    for (auto o = m.cvoh_iter(v0); o.is_valid(); ++o) {
      const auto f = m.face_handle(*o);
      if (f == fl || f == fr) continue;
      const Eigen::Vector3d a = eigen(m.point(m.to_vertex_handle(*o)));
      const Eigen::Vector3d b = eigen(m.point(m.to_vertex_handle(m.next_halfedge_handle(*o))));
      const Eigen::Vector3d before = triangle_normal(p0, a, b), after = triangle_normal(p1, a, b);
      if (after.norm() < 1e-12 * std::max(1.0, before.norm()) ||
          after.normalized().dot(before.normalized()) < min_cos_)
        return false;
    }
    return true;
  }

  LabelledMesh& lm_;
  double longest_, min_cos_;
  std::map<std::int32_t, std::size_t> faces_of_label_;
};

// Collapses edges shorter than `shortest`, moving the end with fewer labels into the other,
// under CollapseRule; then drops what was deleted.
void collapse_short_edges(LabelledMesh& lm, double shortest, double longest, double min_cos) {
  Mesh& m = lm.mesh;
  m.request_vertex_status();
  m.request_edge_status();
  m.request_face_status();
  m.request_halfedge_status();
  CollapseRule rule(lm, longest, min_cos);
  for (const auto e : m.edges()) {
    if (m.status(e).deleted()) continue;
    const auto h = m.halfedge_handle(e, 0), o = m.halfedge_handle(e, 1);
    if ((m.point(m.from_vertex_handle(h)) - m.point(m.to_vertex_handle(h))).norm() >= shortest)
      continue;
    const bool from_first = labels_around(lm, m.from_vertex_handle(h)).size() <=
                            labels_around(lm, m.to_vertex_handle(h)).size();
    for (const auto candidate : from_first ? std::array{h, o} : std::array{o, h})
      if (rule.allowed(candidate)) {
        rule.collapse(candidate);
        break;
      }
  }
  m.garbage_collection();
}

}  // namespace

LabelledRemesh remesh_keeping_labels(const IndexedMesh& mesh,
                                     const std::vector<std::int32_t>& labels,
                                     const SurfaceProjection& project,
                                     const LabelledRemeshOptions& options,
                                     const BorderProjection& border) {
  if (labels.size() != mesh.triangles.size())
    throw InvalidMesh("remeshing: " + std::to_string(labels.size()) + " labels for " +
                      std::to_string(mesh.triangles.size()) + " faces");
  if (!(options.target_edge_mm > 0)) throw UsageError("remeshing: target_edge_mm must be positive");
  const double length = options.target_edge_mm;
  const double min_cos = std::cos(options.max_normal_turn_deg * std::numbers::pi / 180);
  LabelledRemesh current{mesh, labels, {}};
  for (std::size_t v = 0; v < mesh.positions.size(); ++v)
    current.source_vertex.push_back(static_cast<std::int64_t>(v));
  for (int round = 0; round < options.iterations; ++round) {
    LabelledMesh lm(current.mesh, current.labels, current.source_vertex);
    split_long_edges(lm, 4.0 / 3.0 * length, project);
    collapse_short_edges(lm, 4.0 / 5.0 * length, 4.0 / 3.0 * length, min_cos);
    flip_to_valence_six(lm, min_cos);
    if (border) move_borders_onto_curves(lm, border, min_cos);
    relax_tangentially(lm, project);
    if (border && round + 1 == options.iterations)  // what a blocked move left, once relaxed
      move_borders_onto_curves(lm, border, min_cos);
    current = lm.to_remesh();
  }
  return current;
}

}  // namespace flexcast
