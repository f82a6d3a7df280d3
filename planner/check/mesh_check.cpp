#include "planner/check/mesh_check.h"

#include <tbb/parallel_sort.h>

#include <cmath>
#include <numbers>
#include <numeric>

#include "planner/check/self_intersection.h"
#include "planner/geometry/exact_predicates.h"
#include "planner/mesh/disjoint_sets.h"
#include "planner/text_format.h"

namespace flexcast {
namespace {

/// A directed edge of a face: (lo, hi) plus which face and whether it runs lo→hi.
struct HalfEdge {
  std::uint32_t lo, hi, face;
  std::uint8_t corner;  // corner of `face` the edge starts from
  bool forward;         // runs lo → hi
};

std::string edge_name(std::uint32_t a, std::uint32_t b) {
  return "edge (" + std::to_string(a) + ", " + std::to_string(b) + ")";
}

class Checker {
 public:
  Checker(const IndexedMesh& mesh, const MeshCheckOptions& options) : m_(mesh), o_(options) {}

  MeshCheckResult run() {
    r_.vertices = m_.positions.size();
    r_.faces = m_.triangles.size();
    r_.bbox_mm = bounding_box(m_);
    measure_faces();
    analyse_edges();
    analyse_vertices();
    analyse_components_and_genus();
    if (o_.find_self_intersections) analyse_self_intersections();
    summarise();
    return std::move(r_);
  }

 private:
  void measure_faces() {
    degenerate_.assign(m_.triangles.size(), false);
    const Eigen::Vector3d center = 0.5 * (r_.bbox_mm.min + r_.bbox_mm.max);
    long double volume6 = 0, area2 = 0;
    const double cos_needle = std::cos(o_.needle_min_angle_deg * std::numbers::pi / 180.0);
    for (std::size_t f = 0; f < m_.triangles.size(); ++f) {
      const Triangle& t = m_.triangles[f];
      const Eigen::Vector3d a = m_.positions[t[0]] - center, b = m_.positions[t[1]] - center,
                            c = m_.positions[t[2]] - center;
      volume6 += a.dot(b.cross(c));
      area2 += (b - a).cross(c - a).norm();
      const bool repeated = t[0] == t[1] || t[1] == t[2] || t[0] == t[2];
      if (repeated || collinear(m_.positions[t[0]], m_.positions[t[1]], m_.positions[t[2]])) {
        degenerate_[f] = true;
        if (r_.degenerate_faces++ == 0) first_degenerate_ = f;
        continue;
      }
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3d u = (m_.positions[t[(k + 1) % 3]] - m_.positions[t[k]]).normalized();
        const Eigen::Vector3d v = (m_.positions[t[(k + 2) % 3]] - m_.positions[t[k]]).normalized();
        if (u.dot(v) > cos_needle) {
          if (r_.needle_faces++ == 0) first_needle_ = f;
          break;
        }
      }
    }
    r_.volume_ml = static_cast<double>(volume6 / 6.0L) / 1000.0;
    r_.area_cm2 = static_cast<double>(area2 / 2.0L) / 100.0;
  }

  void analyse_edges() {
    const std::size_t F = m_.triangles.size();
    std::vector<HalfEdge> half(3 * F);
    for (std::uint32_t f = 0; f < F; ++f)
      for (std::uint8_t k = 0; k < 3; ++k) {
        const std::uint32_t a = m_.triangles[f][k], b = m_.triangles[f][(k + 1) % 3];
        half[3 * f + k] = {std::min(a, b), std::max(a, b), f, k, a < b};
      }
    tbb::parallel_sort(half.begin(), half.end(), [](const HalfEdge& x, const HalfEdge& y) {
      return x.lo != y.lo ? x.lo < y.lo : (x.hi != y.hi ? x.hi < y.hi : x.face < y.face);
    });
    corner_sets_ = std::make_unique<DisjointSets>(3 * F);
    neighbours_.assign(3 * F, {UINT32_MAX, false});
    DisjointSets boundary_vertices(m_.positions.size());
    std::vector<bool> on_boundary(m_.positions.size(), false);
    for (std::size_t i = 0; i < half.size();) {
      std::size_t j = i;
      while (j < half.size() && half[j].lo == half[i].lo && half[j].hi == half[i].hi) ++j;
      const std::size_t uses = j - i;
      const HalfEdge& e = half[i];
      if (e.lo == e.hi) {  // edge of a face with a repeated index: already a degenerate face
        i = j;
        continue;
      }
      if (uses == 1) {
        if (r_.boundary_edges++ == 0) first_boundary_ = edge_name(e.lo, e.hi);
        boundary_vertices.unite(e.lo, e.hi);
        on_boundary[e.lo] = on_boundary[e.hi] = true;
      } else if (uses == 2) {
        const HalfEdge& g = half[i + 1];
        const bool same_direction = e.forward == g.forward;
        if (same_direction && r_.flipped_faces == 0 && first_misoriented_.empty())
          first_misoriented_ = "faces " + std::to_string(e.face) + " and " +
                               std::to_string(g.face) + " along " + edge_name(e.lo, e.hi);
        neighbours_[3 * e.face + e.corner] = {g.face, same_direction};
        neighbours_[3 * g.face + g.corner] = {e.face, same_direction};
        // Corners at the same vertex across this edge belong to one fan.
        for (std::uint32_t v : {e.lo, e.hi})
          corner_sets_->unite(corner_of(e.face, v), corner_of(g.face, v));
      } else {
        if (r_.non_manifold_edges++ == 0)
          first_non_manifold_edge_ =
              edge_name(e.lo, e.hi) + " shared by " + std::to_string(uses) + " faces";
      }
      ++r_.edges;
      i = j;
    }
    for (std::uint32_t v = 0; v < m_.positions.size(); ++v)
      if (on_boundary[v] && boundary_vertices.find(v) == v) ++r_.boundary_loops;
  }

  std::uint32_t corner_of(std::uint32_t face, std::uint32_t vertex) const {
    const Triangle& t = m_.triangles[face];
    return 3 * face + (t[0] == vertex ? 0 : t[1] == vertex ? 1 : 2);
  }

  void analyse_vertices() {
    // A vertex is manifold when all its corners form one fan (one set of corner_sets_).
    std::vector<std::uint32_t> fan_of(m_.positions.size(), UINT32_MAX);
    std::vector<bool> counted(m_.positions.size(), false);
    for (std::uint32_t f = 0; f < m_.triangles.size(); ++f)
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t v = m_.triangles[f][k];
        const std::uint32_t fan = corner_sets_->find(3 * f + k);
        if (fan_of[v] == UINT32_MAX) {
          fan_of[v] = fan;
        } else if (fan_of[v] != fan && !counted[v] && !degenerate_[f]) {
          counted[v] = true;
          if (r_.non_manifold_vertices++ == 0) first_non_manifold_vertex_ = v;
        }
      }
    used_vertices_ = 0;
    for (std::uint32_t v = 0; v < m_.positions.size(); ++v)
      used_vertices_ += fan_of[v] != UINT32_MAX;
    r_.manifold = r_.non_manifold_edges == 0 && r_.non_manifold_vertices == 0;
    r_.watertight = r_.boundary_edges == 0;
  }

  void analyse_components_and_genus() {
    const std::size_t F = m_.triangles.size();
    DisjointSets vertex_sets(m_.positions.size());
    for (const Triangle& t : m_.triangles) {
      vertex_sets.unite(t[0], t[1]);
      vertex_sets.unite(t[1], t[2]);
    }
    list_components(vertex_sets);

    // Orientation: propagate a flip flag over manifold edges; a contradiction means the surface
    // is not orientable (a Möbius band). Faces in the minority of their component are "flipped".
    std::vector<std::int8_t> flip(F, -1);
    r_.orientable = true;
    std::vector<std::uint32_t> stack;
    for (std::uint32_t seed = 0; seed < F; ++seed) {
      if (flip[seed] >= 0) continue;
      flip[seed] = 0;
      stack.assign(1, seed);
      std::size_t in_component = 0, flipped = 0;
      std::uint32_t first_flipped = UINT32_MAX, first_unflipped = seed;
      while (!stack.empty()) {
        const std::uint32_t f = stack.back();
        stack.pop_back();
        ++in_component;
        if (flip[f]) {
          ++flipped;
          first_flipped = std::min(first_flipped, f);
        }
        for (int k = 0; k < 3; ++k) {
          const auto [g, same_direction] = neighbours_[3 * f + k];
          if (g == UINT32_MAX) continue;
          const std::int8_t want = static_cast<std::int8_t>(flip[f] ^ same_direction);
          if (flip[g] < 0) {
            flip[g] = want;
            stack.push_back(g);
          } else if (flip[g] != want && r_.orientable) {
            r_.orientable = false;
            first_non_orientable_ = f;
          }
        }
      }
      const bool minority_is_flipped = flipped * 2 <= in_component;
      const std::size_t minority = minority_is_flipped ? flipped : in_component - flipped;
      if (minority && r_.flipped_faces == 0)
        first_flipped_face_ = minority_is_flipped ? first_flipped : first_unflipped;
      r_.flipped_faces += minority;
    }
    if (!r_.orientable) r_.flipped_faces = 0;
    r_.consistently_oriented = r_.orientable && r_.flipped_faces == 0;
    r_.outward = r_.consistently_oriented && r_.volume_ml > 0;

    // Genus from Euler's formula, per component: V - E + F = 2 - 2g - b.
    if (r_.manifold && r_.orientable) {
      const auto chi = static_cast<long long>(used_vertices_) - static_cast<long long>(r_.edges) +
                       static_cast<long long>(F);
      const long long twice_genus = 2 * static_cast<long long>(r_.components) - chi -
                                    static_cast<long long>(r_.boundary_loops);
      if (twice_genus >= 0 && twice_genus % 2 == 0) r_.genus = static_cast<int>(twice_genus / 2);
    }
  }

  /// Fills components and component_list (faces, signed volume, box), largest volume first.
  void list_components(DisjointSets& vertex_sets) {
    std::vector<std::uint32_t> index_of(m_.positions.size(), UINT32_MAX);
    std::vector<long double> volume6;
    const Eigen::Vector3d center = 0.5 * (r_.bbox_mm.min + r_.bbox_mm.max);
    for (const Triangle& t : m_.triangles) {
      std::uint32_t& index = index_of[vertex_sets.find(t[0])];
      if (index == UINT32_MAX) {
        index = static_cast<std::uint32_t>(r_.component_list.size());
        r_.component_list.push_back({0, 0, {m_.positions[t[0]], m_.positions[t[0]]}});
        volume6.push_back(0);
      }
      MeshComponent& c = r_.component_list[index];
      ++c.faces;
      const Eigen::Vector3d a = m_.positions[t[0]] - center, b = m_.positions[t[1]] - center,
                            d = m_.positions[t[2]] - center;
      volume6[index] += a.dot(b.cross(d));
      for (int k = 0; k < 3; ++k) {
        c.bbox_mm.min = c.bbox_mm.min.cwiseMin(m_.positions[t[k]]);
        c.bbox_mm.max = c.bbox_mm.max.cwiseMax(m_.positions[t[k]]);
      }
    }
    for (std::size_t i = 0; i < volume6.size(); ++i)
      r_.component_list[i].volume_ml = static_cast<double>(volume6[i] / 6.0L) / 1000.0;
    std::stable_sort(
        r_.component_list.begin(), r_.component_list.end(),
        [](const MeshComponent& x, const MeshComponent& y) { return x.volume_ml > y.volume_ml; });
    r_.components = r_.component_list.size();
  }

  void analyse_self_intersections() {
    const SelfIntersectionResult found = find_self_intersections(m_, degenerate_);
    r_.self_intersections = found.pair_count;
    r_.intersecting_pairs = found.pairs;
  }

  void error(const std::string& key, std::size_t count, const std::string& example,
             const std::string& what, const std::string& fix) {
    r_.errors.push_back({key, count, example,
                         std::to_string(count) + " " + what + ", e.g. " + example + "; " + fix});
  }
  void warning(const std::string& key, std::size_t count, const std::string& example,
               const std::string& message) {
    r_.warnings.push_back({key, count, example, message});
  }

  void summarise() {
    if (r_.non_manifold_edges)
      error("non_manifold_edges", r_.non_manifold_edges, first_non_manifold_edge_,
            "non-manifold edges (three or more faces on one edge)",
            "remove duplicated or dangling faces (MeshLab: Select non-manifold edges, delete)");
    if (r_.non_manifold_vertices)
      error("non_manifold_vertices", r_.non_manifold_vertices,
            "vertex " + std::to_string(first_non_manifold_vertex_),
            "non-manifold vertices (faces meet there in separate fans)",
            "split or remove them (MeshLab: Repair non-manifold vertices)");
    if (r_.boundary_edges)
      error("holes", r_.boundary_loops, first_boundary_,
            "holes (" + std::to_string(r_.boundary_edges) +
                " boundary edges); the mesh is not watertight",
            "close them (MeshLab: Close holes)");
    if (!r_.orientable)
      error("non_orientable", 1, "face " + std::to_string(first_non_orientable_),
            "non-orientable region (the surface has no consistent inside)", "rebuild the surface");
    if (r_.flipped_faces)
      error("flipped_faces", r_.flipped_faces,
            "face " + std::to_string(first_flipped_face_) +
                (first_misoriented_.empty() ? "" : " (" + first_misoriented_ + ")"),
            "faces oriented against their neighbours",
            "re-orient them (MeshLab: Re-orient all faces coherently)");
    if (r_.consistently_oriented && r_.volume_ml <= 0)
      error("inward_normals", r_.faces, "face 0",
            "faces point inward (the signed volume is negative)",
            "invert the face orientation (MeshLab: Invert faces orientation)");
    if (r_.degenerate_faces)
      error("degenerate_faces", r_.degenerate_faces, "face " + std::to_string(first_degenerate_),
            "degenerate faces (zero area: repeated or collinear corners)",
            "remove them (MeshLab: Remove zero area faces)");
    if (r_.self_intersections) {
      const auto [i, j] = r_.intersecting_pairs.front();
      error("self_intersections", r_.self_intersections,
            "faces " + std::to_string(i) + " and " + std::to_string(j), "pairs of faces intersect",
            "separate overlapping shells or remove the fold (MeshLab: Select self intersecting "
            "faces)");
    }
    if (r_.components > 1 && !o_.allow_components)
      error("components", r_.components,
            "the mesh has " + std::to_string(r_.components) + " pieces",
            "connected components; a mold needs exactly one", "keep the main piece or join them");

    if (o_.allow_components) warn_inward_components();
    if (r_.faces > o_.face_budget)
      warning("face_budget", r_.faces, std::to_string(r_.faces) + " faces",
              std::to_string(r_.faces) + " faces exceed the " + std::to_string(o_.face_budget) +
                  "-face budget; simplify the mesh for speed (MeshLab: Quadric edge collapse "
                  "decimation)");
    if (r_.needle_faces)
      warning("needle_faces", r_.needle_faces, "face " + std::to_string(first_needle_),
              std::to_string(r_.needle_faces) + " needle triangles (an angle under " +
                  format_number(o_.needle_min_angle_deg) + " deg), e.g. face " +
                  std::to_string(first_needle_) +
                  "; consider remeshing (MeshLab: Isotropic explicit remeshing)");
    // The largest dimension decides the scale; a thin axis (a coin, a relief) is not a size
    // problem.
    const Eigen::Vector3d size = r_.bbox_mm.size();
    Eigen::Index axis = 0;
    const double largest = size.maxCoeff(&axis);
    const char* axis_names[3] = {"x", "y", "z"};
    if (largest < o_.min_dimension_mm || largest > o_.max_dimension_mm)
      warning("size_range", 1,
              std::string(axis_names[axis]) + " = " + format_number(largest) + " mm",
              "the largest dimension (along " + std::string(axis_names[axis]) + ") is " +
                  format_number(largest) + " mm, outside the castable range " +
                  format_number(o_.min_dimension_mm) + "-" + format_number(o_.max_dimension_mm) +
                  " mm; scale it with --size-mm or read it with --units");
  }

  /// A mold's pieces each enclose positive volume; a negative one is inside out (or a void).
  void warn_inward_components() {
    std::size_t inward = 0, first = 0;
    for (std::size_t i = 0; i < r_.component_list.size(); ++i)
      if (r_.component_list[i].volume_ml < 0 && inward++ == 0) first = i;
    if (!inward || r_.components < 2) return;
    warning("inward_components", inward, "component " + std::to_string(first + 1),
            std::to_string(inward) + " components enclose a negative volume, e.g. component " +
                std::to_string(first + 1) + " (" +
                format_number(r_.component_list[first].volume_ml) +
                " ml): inward normals, or a void inside another piece");
  }

  const IndexedMesh& m_;
  const MeshCheckOptions& o_;
  MeshCheckResult r_;
  std::vector<bool> degenerate_;
  std::unique_ptr<DisjointSets> corner_sets_;
  std::vector<std::pair<std::uint32_t, bool>>
      neighbours_;  // per face edge: (face across, same direction)
  std::size_t used_vertices_ = 0;
  std::size_t first_degenerate_ = 0, first_needle_ = 0, first_non_manifold_vertex_ = 0;
  std::size_t first_non_orientable_ = 0, first_flipped_face_ = 0;
  std::string first_boundary_, first_non_manifold_edge_, first_misoriented_;
};

}  // namespace

MeshCheckResult run_mesh_check(const IndexedMesh& mesh_mm, const MeshCheckOptions& options) {
  return Checker(mesh_mm, options).run();
}

}  // namespace flexcast
