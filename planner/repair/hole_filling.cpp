#include "planner/repair/hole_filling.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <unordered_map>

#include "planner/repair/face_adjacency.h"
#include "planner/text_format.h"

namespace flexcast::repair {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

/// Triangulates one loop (vertex indices in the order the patch must run) with the least area.
class LoopTriangulator {
 public:
  LoopTriangulator(const IndexedMesh& mesh, const std::vector<std::uint32_t>& loop,
                   double min_angle_deg)
      : m_(mesh),
        loop_(loop),
        n_(loop.size()),
        cos_limit_(std::cos(min_angle_deg * std::numbers::pi / 180.0)) {}

  /// Least-area triangulation, thin triangles only where nothing else exists; empty when every
  /// triangulation has a triangle without area.
  std::vector<Triangle> run(double* area_mm2) {
    std::vector<Triangle> out;
    solve();
    if (!(cost_[n_ - 1] < kInfinity)) return out;
    emit(0, n_ - 1, out);
    *area_mm2 = 0;
    for (const Triangle& t : out) *area_mm2 += area(t);
    return out;
  }

 private:
  double area(const Triangle& t) const {
    return 0.5 * (m_.positions[t[1]] - m_.positions[t[0]])
                     .cross(m_.positions[t[2]] - m_.positions[t[0]])
                     .norm();
  }

  double weight(std::size_t i, std::size_t k, std::size_t j) const {
    const Triangle t{loop_[i], loop_[k], loop_[j]};
    const double a = area(t);
    if (!(a > 0)) return kInfinity;
    for (int c = 0; c < 3; ++c) {
      const Eigen::Vector3d u = (m_.positions[t[(c + 1) % 3]] - m_.positions[t[c]]).normalized();
      const Eigen::Vector3d v = (m_.positions[t[(c + 2) % 3]] - m_.positions[t[c]]).normalized();
      if (u.dot(v) > cos_limit_) return a + penalty_;
    }
    return a;
  }

  void solve() {
    cost_.assign(n_ * n_, kInfinity);
    split_.assign(n_ * n_, 0);
    for (std::size_t i = 0; i + 1 < n_; ++i) cost_[i * n_ + i + 1] = 0;
    for (std::size_t gap = 2; gap < n_; ++gap)
      for (std::size_t i = 0; i + gap < n_; ++i) {
        const std::size_t j = i + gap;
        for (std::size_t k = i + 1; k < j; ++k) {
          const double c = cost_[i * n_ + k] + cost_[k * n_ + j] + weight(i, k, j);
          if (c < cost_[i * n_ + j]) {
            cost_[i * n_ + j] = c;
            split_[i * n_ + j] = static_cast<std::uint32_t>(k);
          }
        }
      }
  }

  void emit(std::size_t i, std::size_t j, std::vector<Triangle>& out) const {
    if (j < i + 2) return;
    const std::size_t k = split_[i * n_ + j];
    out.push_back({loop_[i], loop_[k], loop_[j]});
    emit(i, k, out);
    emit(k, j, out);
  }

  const IndexedMesh& m_;
  const std::vector<std::uint32_t>& loop_;
  std::size_t n_;
  double cos_limit_, penalty_ = 1e6;  // added per thin triangle, mm2
  std::vector<double> cost_;
  std::vector<std::uint32_t> split_;
};

double surface_area_mm2(const IndexedMesh& mesh) {
  double area = 0;
  for (const Triangle& t : mesh.triangles)
    area += 0.5 * (mesh.positions[t[1]] - mesh.positions[t[0]])
                      .cross(mesh.positions[t[2]] - mesh.positions[t[0]])
                      .norm();
  return area;
}

// Boundary loops in the direction a patch runs them (opposite to the faces' boundary edges), or
// empty with `failure` set when a vertex starts two loop edges.
std::vector<std::vector<std::uint32_t>> boundary_loops(const IndexedMesh& mesh,
                                                       std::string& failure) {
  const FaceAdjacency adjacency = build_face_adjacency(mesh);
  std::unordered_map<std::uint32_t, std::uint32_t> next;
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      if (adjacency.uses[3 * f + k] != 1) continue;
      const std::uint32_t a = mesh.triangles[f][k], b = mesh.triangles[f][(k + 1) % 3];
      if (!next.emplace(b, a).second) {
        failure = "the boundary touches itself at vertex " + std::to_string(b);
        return {};
      }
    }
  std::vector<std::vector<std::uint32_t>> loops;
  std::unordered_map<std::uint32_t, bool> done;
  for (const auto& [start, unused] : next) {
    if (done[start]) continue;
    std::vector<std::uint32_t> loop;
    for (std::uint32_t v = start; !done[v]; v = next.count(v) ? next[v] : start) {
      done[v] = true;
      loop.push_back(v);
      if (!next.count(v)) {
        failure = "the boundary through vertex " + std::to_string(v) + " does not close";
        return {};
      }
    }
    loops.push_back(std::move(loop));
  }
  return loops;
}

HoleReport measure_loop(const IndexedMesh& mesh, const std::vector<std::uint32_t>& loop) {
  HoleReport hole;
  hole.boundary_edges = loop.size();
  for (std::size_t i = 0; i < loop.size(); ++i) {
    const Eigen::Vector3d& p = mesh.positions[loop[i]];
    hole.perimeter_mm += (mesh.positions[loop[(i + 1) % loop.size()]] - p).norm();
    for (std::size_t j = i + 1; j < loop.size(); ++j)
      hole.span_mm = std::max(hole.span_mm, (mesh.positions[loop[j]] - p).norm());
  }
  return hole;
}

// A fan around the loop's centre, for loops too long for the DP.
std::vector<Triangle> centre_fan(IndexedMesh& mesh, const std::vector<std::uint32_t>& loop,
                                 double* area_mm2) {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (std::uint32_t v : loop) centre += mesh.positions[v];
  mesh.positions.push_back(centre / static_cast<double>(loop.size()));
  const auto c = static_cast<std::uint32_t>(mesh.positions.size() - 1);
  std::vector<Triangle> fan;
  *area_mm2 = 0;
  for (std::size_t i = 0; i < loop.size(); ++i) {
    fan.push_back({loop[i], loop[(i + 1) % loop.size()], c});
    const auto& P = mesh.positions;
    *area_mm2 += 0.5 * (P[fan.back()[1]] - P[fan.back()[0]]).cross(P[c] - P[fan.back()[0]]).norm();
  }
  return fan;
}

}  // namespace

HoleFillResult fill_holes_in_place(IndexedMesh& mesh, std::vector<std::uint8_t>* flags,
                                   const HoleFillOptions& options) {
  HoleFillResult result;
  const std::vector<std::vector<std::uint32_t>> loops = boundary_loops(mesh, result.failure);
  if (!result.failure.empty() || loops.empty()) return result;
  const double total_area = surface_area_mm2(mesh);
  IndexedMesh patched = mesh;
  std::vector<Triangle> added;
  for (const std::vector<std::uint32_t>& loop : loops) {
    HoleReport hole = measure_loop(patched, loop);
    std::vector<Triangle> patch;
    if (loop.size() > options.max_loop_for_dp) {
      patch = centre_fan(patched, loop, &hole.area_mm2);
    } else {
      LoopTriangulator triangulator(patched, loop, options.min_angle_deg);
      patch = triangulator.run(&hole.area_mm2);
      if (patch.empty()) patch = centre_fan(patched, loop, &hole.area_mm2);
    }
    result.holes.push_back(hole);
    if (hole.area_mm2 > options.max_area_fraction * total_area) {
      result.failure =
          "a hole of " + std::to_string(hole.boundary_edges) + " edges (perimeter " +
          format_number(hole.perimeter_mm) + " mm, span " + format_number(hole.span_mm) +
          " mm) needs a patch of " + format_number(hole.area_mm2) + " mm2, " +
          format_number(100 * hole.area_mm2 / total_area) + " % of the surface (more than " +
          format_number(100 * options.max_area_fraction) + " %): too large to close faithfully";
      return result;
    }
    added.insert(added.end(), patch.begin(), patch.end());
  }
  mesh = std::move(patched);
  mesh.triangles.insert(mesh.triangles.end(), added.begin(), added.end());
  if (flags) flags->resize(mesh.triangles.size(), 0);
  result.added_faces = added.size();
  return result;
}

}  // namespace flexcast::repair
