#include "planner/moldgen/vent_planner.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "planner/errors.h"

namespace flexcast {
namespace {

// Vertex adjacency as compressed rows plus area-weighted vertex normals.
struct Adjacency {
  std::vector<std::uint32_t> offsets, neighbours;
  std::vector<Eigen::Vector3d> normals;
};

Adjacency build_adjacency(const IndexedMesh& mesh) {
  const std::size_t n = mesh.positions.size();
  std::vector<std::vector<std::uint32_t>> lists(n);
  Adjacency a;
  a.normals.assign(n, Eigen::Vector3d::Zero());
  for (const Triangle& t : mesh.triangles) {
    const Eigen::Vector3d face_normal = (mesh.positions[t[1]] - mesh.positions[t[0]])
                                            .cross(mesh.positions[t[2]] - mesh.positions[t[0]]);
    for (int k = 0; k < 3; ++k) {
      lists[t[k]].push_back(t[(k + 1) % 3]);
      lists[t[k]].push_back(t[(k + 2) % 3]);
      a.normals[t[k]] += face_normal;
    }
  }
  a.offsets.reserve(n + 1);
  a.offsets.push_back(0);
  for (auto& l : lists) {
    std::sort(l.begin(), l.end());
    l.erase(std::unique(l.begin(), l.end()), l.end());
    a.neighbours.insert(a.neighbours.end(), l.begin(), l.end());
    a.offsets.push_back(static_cast<std::uint32_t>(a.neighbours.size()));
  }
  for (Eigen::Vector3d& nrm : a.normals)
    if (nrm.squaredNorm() > 0) nrm.normalize();
  return a;
}

// Strict "higher than" with the vertex index breaking ties, so plateaus have one maximum.
inline bool higher(double ha, std::uint32_t a, double hb, std::uint32_t b) {
  return ha > hb || (ha == hb && a > b);
}

std::vector<std::uint32_t> maxima_along(const IndexedMesh& mesh, const Adjacency& adj,
                                        const Eigen::Vector3d& up) {
  std::vector<std::uint32_t> maxima;
  const std::size_t n = mesh.positions.size();
  for (std::uint32_t v = 0; v < n; ++v) {
    if (adj.offsets[v] == adj.offsets[v + 1] || adj.normals[v].dot(up) <= 0) continue;
    const double hv = mesh.positions[v].dot(up);
    bool is_max = true;
    for (std::uint32_t i = adj.offsets[v]; i < adj.offsets[v + 1] && is_max; ++i) {
      const std::uint32_t u = adj.neighbours[i];
      is_max = higher(hv, v, mesh.positions[u].dot(up), u);
    }
    if (is_max) maxima.push_back(v);
  }
  return maxima;
}

std::size_t count_maxima_along(const IndexedMesh& mesh, const Adjacency& adj,
                               const Eigen::Vector3d& up) {
  return maxima_along(mesh, adj, up).size();
}

}  // namespace

std::vector<Eigen::Vector3d> spherical_fibonacci(int n) {
  std::vector<Eigen::Vector3d> points;
  points.reserve(static_cast<std::size_t>(std::max(n, 0)));
  const double phi = (std::sqrt(5.0) + 1.0) / 2.0;
  for (int i = 0; i < n; ++i) {
    const double frac = i / phi - std::floor(i / phi);
    const double azimuth = 2.0 * std::numbers::pi * frac;
    const double z = 1.0 - (2.0 * i + 1.0) / n;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    points.emplace_back(r * std::cos(azimuth), r * std::sin(azimuth), z);
  }
  return points;
}

std::vector<std::uint32_t> air_trapping_maxima(const IndexedMesh& cavity_mm,
                                               const Eigen::Vector3d& up) {
  return maxima_along(cavity_mm, build_adjacency(cavity_mm), up.normalized());
}

namespace {

void validate(const IndexedMesh& cavity_mm, const VentPlanOptions& options) {
  if (cavity_mm.positions.empty() || cavity_mm.triangles.empty())
    throw InvalidMesh("vent planning: the cavity surface is empty");
  if (!(options.shaking_angle_deg >= 0 && options.shaking_angle_deg < 90))
    throw InvalidOption("shaking_angle_deg",
                        "must be in [0, 90), got " + std::to_string(options.shaking_angle_deg));
  if (!options.forced_up && options.directions < 1)
    throw InvalidOption("directions",
                        "must be at least 1, got " + std::to_string(options.directions));
  if (options.forced_up && options.forced_up->norm() == 0)
    throw InvalidOption("forced_up", "must be a non-zero vector");
}

// The casting "up": the forced one, or of `options.directions` the one with the fewest air-trapping
// maxima, ties to the one nearest the preferred up. Sets plan.up and plan.most_maxima.
void choose_up(const IndexedMesh& cavity_mm, const Adjacency& adj, const VentPlanOptions& options,
               VentPlan& plan) {
  if (options.forced_up) {
    plan.up = options.forced_up->normalized();
    plan.most_maxima = count_maxima_along(cavity_mm, adj, plan.up);
    return;
  }
  const std::vector<Eigen::Vector3d> dirs = spherical_fibonacci(options.directions);
  std::vector<std::size_t> counts(dirs.size());
  tbb::parallel_for(std::size_t{0}, dirs.size(), [&](std::size_t i) {
    counts[i] = count_maxima_along(cavity_mm, adj, dirs[i]);
  });
  const Eigen::Vector3d preferred = options.preferred_up.normalized();
  std::size_t best = 0;
  for (std::size_t i = 1; i < dirs.size(); ++i) {
    if (counts[i] < counts[best] ||
        (counts[i] == counts[best] && dirs[i].dot(preferred) > dirs[best].dot(preferred)))
      best = i;
  }
  plan.up = dirs[best];
  plan.most_maxima = *std::max_element(counts.begin(), counts.end());
}

// S_v of every vertex v: the maxima (indices into plan.maxima) reached by a flood from v over
// edges into vertices p with (p - v)·up >= -|p - v| sin α. Fills plan.reachable.
void find_reachable_maxima(const IndexedMesh& cavity_mm, const Adjacency& adj,
                           double shaking_angle_deg, VentPlan& plan) {
  const std::size_t n = cavity_mm.positions.size();
  std::vector<std::int32_t> maximum_index(n, -1);
  for (std::size_t k = 0; k < plan.maxima.size(); ++k)
    maximum_index[plan.maxima[k]] = static_cast<std::int32_t>(k);
  const double sin_alpha = std::sin(shaking_angle_deg * std::numbers::pi / 180.0);
  plan.reachable.assign(n, {});
  struct Scratch {
    std::vector<std::uint32_t> stamp, stack;
    std::uint32_t generation = 0;
  };
  tbb::enumerable_thread_specific<Scratch> scratch;
  tbb::parallel_for(std::size_t{0}, n, [&](std::size_t vi) {
    const auto v = static_cast<std::uint32_t>(vi);
    if (adj.offsets[v] == adj.offsets[v + 1]) return;
    Scratch& s = scratch.local();
    if (s.stamp.size() != n) s.stamp.assign(n, 0);
    if (++s.generation == 0) {
      std::fill(s.stamp.begin(), s.stamp.end(), 0);
      s.generation = 1;
    }
    const Eigen::Vector3d& pv = cavity_mm.positions[v];
    std::vector<std::uint32_t>& found = plan.reachable[v];
    s.stack.assign(1, v);
    s.stamp[v] = s.generation;
    while (!s.stack.empty()) {
      const std::uint32_t w = s.stack.back();
      s.stack.pop_back();
      if (maximum_index[w] >= 0) found.push_back(static_cast<std::uint32_t>(maximum_index[w]));
      for (std::uint32_t i = adj.offsets[w]; i < adj.offsets[w + 1]; ++i) {
        const std::uint32_t u = adj.neighbours[i];
        if (s.stamp[u] == s.generation) continue;
        const Eigen::Vector3d d = cavity_mm.positions[u] - pv;
        if (d.dot(plan.up) < -d.norm() * sin_alpha) continue;
        s.stamp[u] = s.generation;
        s.stack.push_back(u);
      }
    }
    std::sort(found.begin(), found.end());
  });
}

// Greedy minimum set cover: the maximum covering most uncovered vertices, ties to the higher.
// The first pick is the pour hole, the others vents. Sets plan.uncovered_vertices too.
void choose_openings(const IndexedMesh& cavity_mm, const Adjacency& adj, VentPlan& plan) {
  const std::size_t n = cavity_mm.positions.size();
  std::vector<char> covered(n, 0);
  std::size_t remaining = 0;
  for (std::size_t v = 0; v < n; ++v) {
    if (plan.reachable[v].empty()) {
      covered[v] = 1;
      if (adj.offsets[v] != adj.offsets[v + 1]) ++plan.uncovered_vertices;
    } else {
      ++remaining;
    }
  }
  std::vector<char> chosen(plan.maxima.size(), 0);
  std::vector<std::uint32_t> picks;
  while (remaining > 0) {
    std::vector<std::size_t> gain(plan.maxima.size(), 0);
    for (std::size_t v = 0; v < n; ++v)
      if (!covered[v])
        for (std::uint32_t m : plan.reachable[v]) ++gain[m];
    std::size_t best = plan.maxima.size();
    for (std::size_t m = 0; m < plan.maxima.size(); ++m) {
      if (chosen[m] || gain[m] == 0) continue;
      if (best == plan.maxima.size() || gain[m] > gain[best] ||
          (gain[m] == gain[best] && cavity_mm.positions[plan.maxima[m]].dot(plan.up) >
                                        cavity_mm.positions[plan.maxima[best]].dot(plan.up)))
        best = m;
    }
    chosen[best] = 1;
    picks.push_back(plan.maxima[best]);
    for (std::size_t v = 0; v < n; ++v) {
      if (covered[v]) continue;
      const auto& r = plan.reachable[v];
      if (std::binary_search(r.begin(), r.end(), static_cast<std::uint32_t>(best))) {
        covered[v] = 1;
        --remaining;
      }
    }
  }
  plan.pour_vertex = picks.front();
  plan.vent_vertices.assign(picks.begin() + 1, picks.end());
}

}  // namespace

VentPlan plan_vents(const IndexedMesh& cavity_mm, const VentPlanOptions& options) {
  validate(cavity_mm, options);
  const Adjacency adj = build_adjacency(cavity_mm);
  VentPlan plan;
  choose_up(cavity_mm, adj, options, plan);
  plan.maxima = maxima_along(cavity_mm, adj, plan.up);
  plan.fewest_maxima = plan.maxima.size();
  if (plan.maxima.empty())
    throw InvalidMesh("vent planning: the cavity has no top; is the surface closed and outward?");
  find_reachable_maxima(cavity_mm, adj, options.shaking_angle_deg, plan);
  choose_openings(cavity_mm, adj, plan);
  return plan;
}

}  // namespace flexcast
