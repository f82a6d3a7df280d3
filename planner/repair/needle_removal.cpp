#include "planner/repair/needle_removal.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "planner/repair/collapse_mesh.h"

namespace flexcast::repair {
namespace {

using Mesh = CollapseMesh;

double smallest_angle_cos(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                          const Eigen::Vector3d& c, bool* flat) {
  const Eigen::Vector3d p[3] = {a, b, c};
  double largest_cos = -1;
  *flat = (b - a).cross(c - a).norm() == 0;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d u = p[(k + 1) % 3] - p[k], v = p[(k + 2) % 3] - p[k];
    if (u.norm() == 0 || v.norm() == 0) return 1;
    largest_cos = std::max(largest_cos, u.normalized().dot(v.normalized()));
  }
  return largest_cos;
}

Eigen::Vector3d point(const Mesh& m, Mesh::VertexHandle v) {
  const auto& p = m.point(v);
  return {p[0], p[1], p[2]};
}

/// The mesh as OpenMesh with the face flags as a property, or nothing when not manifold.
class NeedleRemover {
 public:
  NeedleRemover(const NeedleOptions& options)
      : cos_needle_(std::cos(options.min_angle_deg * std::numbers::pi / 180.0)),
        cos_turn_(std::cos(options.max_normal_turn_deg * std::numbers::pi / 180.0)),
        passes_(options.passes) {}

  bool load(const IndexedMesh& mesh, const std::vector<std::uint8_t>* flags) {
    m_.add_property(flag_);
    for (const Eigen::Vector3d& p : mesh.positions) m_.add_vertex({p.x(), p.y(), p.z()});
    for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
      const Triangle& t = mesh.triangles[f];
      const auto h =
          m_.add_face(m_.vertex_handle(t[0]), m_.vertex_handle(t[1]), m_.vertex_handle(t[2]));
      if (!h.is_valid()) return false;
      m_.property(flag_, h) = flags ? (*flags)[f] : 0;
    }
    return true;
  }

  NeedleResult run() {
    NeedleResult r;
    r.applied = true;
    for (int pass = 0; pass < passes_; ++pass) {
      std::size_t moves = 0;
      for (auto f : m_.faces()) {
        if (m_.status(f).deleted() || !is_needle(f)) continue;
        if (collapse_short_edge(f)) {
          ++r.collapsed;
          ++moves;
        } else if (flip_long_edge(f)) {
          ++r.flipped;
          ++moves;
        }
      }
      if (!moves) break;
    }
    m_.garbage_collection();
    for (auto f : m_.faces()) r.remaining += is_needle(f);
    return r;
  }

  void store(IndexedMesh& mesh, std::vector<std::uint8_t>* flags) const {
    mesh.positions.clear();
    for (auto v : m_.vertices()) mesh.positions.push_back(point(m_, v));
    mesh.triangles.clear();
    if (flags) flags->clear();
    for (auto f : m_.faces()) {
      Triangle t{};
      int k = 0;
      for (auto v : m_.fv_range(f)) t[k++] = static_cast<std::uint32_t>(v.idx());
      mesh.triangles.push_back(t);
      if (flags) flags->push_back(m_.property(flag_, f));
    }
  }

 private:
  bool is_needle(Mesh::FaceHandle f) const {
    Eigen::Vector3d p[3];
    int k = 0;
    for (auto v : m_.fv_range(f)) p[k++] = point(m_, v);
    bool flat = false;
    return smallest_angle_cos(p[0], p[1], p[2], &flat) > cos_needle_ || flat;
  }

  // The faces around `moved` keep their orientation within the limit when it goes to `target`.
  bool faces_stay(Mesh::VertexHandle moved, const Eigen::Vector3d& target,
                  Mesh::VertexHandle partner) {
    for (auto f : m_.vf_range(moved)) {
      Eigen::Vector3d before[3], after[3];
      int k = 0;
      bool has_partner = false;
      for (auto v : m_.fv_range(f)) {
        before[k] = point(m_, v);
        after[k] = v == moved ? target : before[k];
        has_partner |= v == partner;
        ++k;
      }
      if (has_partner) continue;  // this face disappears with the collapse
      const Eigen::Vector3d n0 = (before[1] - before[0]).cross(before[2] - before[0]);
      const Eigen::Vector3d n1 = (after[1] - after[0]).cross(after[2] - after[0]);
      if (n1.norm() == 0 || n0.norm() == 0) return false;
      if (n0.normalized().dot(n1.normalized()) < cos_turn_) return false;
    }
    return true;
  }

  bool collapse_short_edge(Mesh::FaceHandle f) {
    Mesh::HalfedgeHandle shortest, longest;
    double shortest_len = INFINITY, longest_len = 0;
    for (auto h : m_.fh_range(f)) {
      const double len = m_.calc_edge_length(h);
      if (len < shortest_len) shortest_len = len, shortest = h;
      if (len > longest_len) longest_len = len, longest = h;
    }
    if (shortest_len > 0.2 * longest_len) return false;  // a cap: no edge is short
    for (auto h : {shortest, m_.opposite_halfedge_handle(shortest)}) {
      const auto from = m_.from_vertex_handle(h), to = m_.to_vertex_handle(h);
      if (m_.is_boundary(from) || !m_.is_collapse_ok(h) || !faces_stay(from, point(m_, to), to))
        continue;
      m_.collapse(h);
      return true;
    }
    return false;
  }

  bool flip_long_edge(Mesh::FaceHandle f) {
    Mesh::HalfedgeHandle longest;
    double longest_len = 0;
    for (auto h : m_.fh_range(f))
      if (const double len = m_.calc_edge_length(h); len > longest_len)
        longest_len = len, longest = h;
    const auto e = m_.edge_handle(longest);
    if (m_.is_boundary(e) || !m_.is_flip_ok(e)) return false;
    // The two new faces (a, c, d) and (c, b, d) must face the way the old pair did.
    const auto a = point(m_, m_.from_vertex_handle(longest)),
               b = point(m_, m_.to_vertex_handle(longest));
    const auto c = point(m_, m_.to_vertex_handle(m_.next_halfedge_handle(longest)));
    const auto d = point(
        m_, m_.to_vertex_handle(m_.next_halfedge_handle(m_.opposite_halfedge_handle(longest))));
    const Eigen::Vector3d old_normal = (b - a).cross(c - a) + (a - b).cross(d - b);
    const Eigen::Vector3d n1 = (c - d).cross(a - d), n2 = (b - d).cross(c - d);
    if (n1.norm() == 0 || n2.norm() == 0 || old_normal.norm() == 0) return false;
    if (n1.normalized().dot(old_normal.normalized()) < cos_turn_ ||
        n2.normalized().dot(old_normal.normalized()) < cos_turn_)
      return false;
    bool flat = false;
    if (smallest_angle_cos(a, c, d, &flat) > cos_needle_ ||
        smallest_angle_cos(c, b, d, &flat) > cos_needle_)
      return false;
    m_.flip(e);
    return true;
  }

  Mesh m_;
  OpenMesh::FPropHandleT<std::uint8_t> flag_;
  double cos_needle_, cos_turn_;
  int passes_;
};

}  // namespace

std::size_t count_needles(const IndexedMesh& mesh, double min_angle_deg) {
  const double cos_needle = std::cos(min_angle_deg * std::numbers::pi / 180.0);
  std::size_t count = 0;
  for (const Triangle& t : mesh.triangles) {
    bool flat = false;
    count += smallest_angle_cos(mesh.positions[t[0]], mesh.positions[t[1]], mesh.positions[t[2]],
                                &flat) > cos_needle ||
             flat;
  }
  return count;
}

NeedleResult remove_needles_in_place(IndexedMesh& mesh, std::vector<std::uint8_t>* flags,
                                     const NeedleOptions& options) {
  if (count_needles(mesh, options.min_angle_deg) == 0) return {true, 0, 0, 0};
  NeedleRemover remover(options);
  if (!remover.load(mesh, flags)) return {};
  const NeedleResult result = remover.run();
  remover.store(mesh, flags);
  return result;
}

}  // namespace flexcast::repair
