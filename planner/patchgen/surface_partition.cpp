#include "planner/patchgen/surface_partition.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <tuple>

namespace flexcast {
namespace {

// Renumbers labels 0..k-1 in order of first appearance and drops unused ones.
std::size_t compact_labels(std::vector<std::int32_t>& labels) {
  std::vector<std::int32_t> remap;
  std::int32_t next = 0;
  for (std::int32_t& l : labels) {
    if (l < 0) continue;
    if (static_cast<std::size_t>(l) >= remap.size()) remap.resize(l + 1, -1);
    if (remap[l] < 0) remap[l] = next++;
    l = remap[l];
  }
  return static_cast<std::size_t>(next);
}

// Faces the flood could not reach (a disconnected component without a seed) get a region each.
void label_unreached(const FaceGraph& graph, std::vector<std::int32_t>& labels,
                     std::int32_t& next) {
  for (std::uint32_t f = 0; f < labels.size(); ++f) {
    if (labels[f] >= 0) continue;
    std::vector<std::uint32_t> stack{f};
    labels[f] = next;
    while (!stack.empty()) {
      const std::uint32_t g = stack.back();
      stack.pop_back();
      for (std::int32_t h : graph.neighbour[g])
        if (h >= 0 && labels[h] < 0) {
          labels[h] = next;
          stack.push_back(h);
        }
    }
    ++next;
  }
}

}  // namespace

SurfacePartition partition_vsa(const IndexedMesh& mesh, const FaceGraph& graph,
                               const SurfacePartitionOptions& options) {
  const std::size_t nf = mesh.triangles.size();
  SurfacePartition out;
  std::vector<std::uint32_t> seeds =
      farthest_face_seeds(graph, std::max<std::size_t>(1, options.regions));
  std::vector<Eigen::Vector3d> proxy(seeds.size());
  for (std::size_t i = 0; i < seeds.size(); ++i) proxy[i] = graph.normal[seeds[i]];
  std::vector<std::int32_t> labels;
  auto error = [&](std::uint32_t f, std::size_t p) {
    return graph.area_mm2[f] * (graph.normal[f] - proxy[p]).squaredNorm();
  };
  for (int round = 0; round <= options.iterations; ++round) {
    // Partition: grow all regions at once from their seeds, cheapest error first.
    labels.assign(nf, -1);
    using Item = std::tuple<double, std::uint32_t, std::uint32_t>;  // error, face, proxy
    std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
    for (std::size_t p = 0; p < seeds.size(); ++p) {
      labels[seeds[p]] = static_cast<std::int32_t>(p);
      for (std::int32_t g : graph.neighbour[seeds[p]])
        if (g >= 0)
          queue.push({error(g, p), static_cast<std::uint32_t>(g), static_cast<std::uint32_t>(p)});
    }
    while (!queue.empty()) {
      const auto [e, f, p] = queue.top();
      queue.pop();
      if (labels[f] >= 0) continue;
      labels[f] = static_cast<std::int32_t>(p);
      for (std::int32_t g : graph.neighbour[f])
        if (g >= 0 && labels[g] < 0) queue.push({error(g, p), static_cast<std::uint32_t>(g), p});
    }
    std::int32_t next = static_cast<std::int32_t>(seeds.size());
    label_unreached(graph, labels, next);
    if (round == options.iterations) break;
    // Fit: area-weighted mean normal per region; new seed = its face of least error.
    std::vector<Eigen::Vector3d> sum(seeds.size(), Eigen::Vector3d::Zero());
    for (std::uint32_t f = 0; f < nf; ++f)
      if (labels[f] < static_cast<std::int32_t>(seeds.size()))
        sum[labels[f]] += graph.area_mm2[f] * graph.normal[f];
    for (std::size_t p = 0; p < seeds.size(); ++p)
      if (sum[p].norm() > 0) proxy[p] = sum[p].normalized();
    std::vector<double> best(seeds.size(), std::numeric_limits<double>::infinity());
    for (std::uint32_t f = 0; f < nf; ++f) {
      const std::int32_t p = labels[f];
      if (p >= static_cast<std::int32_t>(seeds.size())) continue;
      const double e = error(f, p);
      if (e < best[p]) {
        best[p] = e;
        seeds[p] = f;
      }
    }
  }
  out.distortion = 0;
  for (std::uint32_t f = 0; f < nf; ++f)
    if (labels[f] < static_cast<std::int32_t>(seeds.size())) out.distortion += error(f, labels[f]);
  out.regions = compact_labels(labels);
  out.region_of_face = std::move(labels);
  return out;
}

SurfacePartition partition_voronoi(const IndexedMesh& mesh, const FaceGraph& graph,
                                   const SurfacePartitionOptions& options) {
  const std::size_t nf = mesh.triangles.size();
  SurfacePartition out;
  std::vector<std::uint32_t> seeds =
      farthest_face_seeds(graph, std::max<std::size_t>(1, options.regions));
  DualDistanceResult cells;
  for (int round = 0; round <= options.iterations; ++round) {
    cells = dual_distance(graph, seeds);
    if (round == options.iterations) break;
    // Lloyd: move every seed to the face of its cell nearest to the cell's area centroid.
    std::vector<Eigen::Vector3d> centroid(seeds.size(), Eigen::Vector3d::Zero());
    std::vector<double> area(seeds.size(), 0.0);
    for (std::uint32_t f = 0; f < nf; ++f) {
      const std::int32_t s = cells.nearest[f];
      if (s < 0) continue;
      centroid[s] += graph.area_mm2[f] * graph.centroid[f];
      area[s] += graph.area_mm2[f];
    }
    std::vector<double> best(seeds.size(), std::numeric_limits<double>::infinity());
    std::vector<std::uint32_t> moved = seeds;
    for (std::uint32_t f = 0; f < nf; ++f) {
      const std::int32_t s = cells.nearest[f];
      if (s < 0 || area[s] <= 0) continue;
      const double d = (graph.centroid[f] - centroid[s] / area[s]).squaredNorm();
      if (d < best[s]) {
        best[s] = d;
        moved[s] = f;
      }
    }
    if (moved == seeds) break;
    seeds = std::move(moved);
  }
  std::vector<std::int32_t> labels = cells.nearest;
  std::int32_t next = static_cast<std::int32_t>(seeds.size());
  label_unreached(graph, labels, next);
  for (std::uint32_t f = 0; f < nf; ++f)
    if (std::isfinite(cells.distance_mm[f]))
      out.distortion += graph.area_mm2[f] * cells.distance_mm[f] * cells.distance_mm[f];
  out.regions = compact_labels(labels);
  out.region_of_face = std::move(labels);
  return out;
}

}  // namespace flexcast
