#include "planner/repair/mesh_cleanup.h"

#include <algorithm>
#include <numeric>

#include "planner/repair/component_filter.h"
#include "planner/repair/face_adjacency.h"

namespace flexcast::repair {
namespace {

bool same_position(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return a.x() == b.x() && a.y() == b.y() && a.z() == b.z();
}

std::uint32_t corner_of(const Triangle& t, std::uint32_t vertex) {
  return t[0] == vertex ? 0 : t[1] == vertex ? 1 : 2;
}

// Flip flag per face that makes each component consistent (minority flipped); empty if one is
// not orientable.
std::vector<std::uint8_t> consistent_flips(const IndexedMesh& mesh,
                                           const FaceAdjacency& adjacency) {
  const std::size_t F = mesh.triangles.size();
  std::vector<std::int8_t> flip(F, -1);
  std::vector<std::uint8_t> result(F, 0);
  std::vector<std::uint32_t> stack, members;
  for (std::uint32_t seed = 0; seed < F; ++seed) {
    if (flip[seed] >= 0) continue;
    flip[seed] = 0;
    stack.assign(1, seed);
    members.clear();
    std::size_t flipped = 0;
    while (!stack.empty()) {
      const std::uint32_t f = stack.back();
      stack.pop_back();
      members.push_back(f);
      flipped += flip[f];
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t g = adjacency.across[3 * f + k];
        if (g == kNoFace) continue;
        const auto want = static_cast<std::int8_t>(flip[f] ^ adjacency.same_direction[3 * f + k]);
        if (flip[g] < 0) {
          flip[g] = want;
          stack.push_back(g);
        } else if (flip[g] != want) {
          return {};
        }
      }
    }
    const bool minority_flipped = flipped * 2 <= members.size();
    for (std::uint32_t f : members) result[f] = minority_flipped ? flip[f] : !flip[f];
  }
  return result;
}

}  // namespace

std::size_t weld_exact_duplicates_in_place(IndexedMesh& mesh) {
  std::vector<std::uint32_t> order(mesh.positions.size());
  std::iota(order.begin(), order.end(), 0u);
  const auto& P = mesh.positions;
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    return std::lexicographical_compare(P[a].data(), P[a].data() + 3, P[b].data(), P[b].data() + 3);
  });
  std::vector<std::uint32_t> target(P.size());
  std::iota(target.begin(), target.end(), 0u);
  std::size_t merged = 0;
  for (std::size_t i = 1; i < order.size(); ++i)
    if (same_position(P[order[i]], P[order[i - 1]])) {
      target[order[i]] = target[order[i - 1]];
      ++merged;
    }
  for (Triangle& t : mesh.triangles)
    for (std::uint32_t& v : t) v = target[v];
  return merged;
}

BadFaces remove_bad_faces_in_place(IndexedMesh& mesh, std::vector<std::uint8_t>* flags) {
  BadFaces bad;
  const std::size_t F = mesh.triangles.size();
  std::vector<std::uint8_t> keep(F, 1);
  std::vector<std::pair<Triangle, std::uint32_t>> sorted;
  sorted.reserve(F);
  for (std::uint32_t f = 0; f < F; ++f) {
    Triangle t = mesh.triangles[f];
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) {
      keep[f] = 0;
      ++bad.repeated_corner;
      continue;
    }
    std::sort(t.begin(), t.end());
    sorted.emplace_back(t, f);
  }
  std::sort(sorted.begin(), sorted.end());
  for (std::size_t i = 1; i < sorted.size(); ++i)
    if (sorted[i].first == sorted[i - 1].first) {
      keep[sorted[i].second] = 0;
      ++bad.duplicates;
    }
  if (bad.repeated_corner + bad.duplicates) keep_faces_in_place(mesh, keep, flags);
  return bad;
}

std::size_t split_non_manifold_vertices_in_place(IndexedMesh& mesh) {
  const FaceAdjacency adjacency = build_face_adjacency(mesh);
  const std::size_t F = mesh.triangles.size();
  DisjointSets fans(3 * F);
  for (std::uint32_t f = 0; f < F; ++f)
    for (std::uint32_t k = 0; k < 3; ++k) {
      const std::uint32_t g = adjacency.across[3 * f + k];
      if (g == kNoFace) continue;
      for (std::uint32_t v : {mesh.triangles[f][k], mesh.triangles[f][(k + 1) % 3]})
        fans.unite(3 * f + corner_of(mesh.triangles[f], v),
                   3 * g + corner_of(mesh.triangles[g], v));
    }
  // The first fan met at a vertex keeps it; every other fan gets a copy.
  std::vector<std::uint32_t> fan_of_vertex(mesh.positions.size(), kNoFace);
  std::vector<std::uint32_t> copy_of_fan(3 * F, kNoFace);
  std::vector<std::uint8_t> split(mesh.positions.size(), 0);
  for (std::uint32_t f = 0; f < F; ++f)
    for (std::uint32_t k = 0; k < 3; ++k) {
      std::uint32_t& v = mesh.triangles[f][k];
      const std::uint32_t fan = fans.find(3 * f + k);
      if (fan_of_vertex[v] == kNoFace) fan_of_vertex[v] = fan;
      if (fan_of_vertex[v] == fan) continue;
      if (copy_of_fan[fan] == kNoFace) {
        copy_of_fan[fan] = static_cast<std::uint32_t>(mesh.positions.size());
        mesh.positions.push_back(mesh.positions[v]);
        split[v] = 1;
      }
      v = copy_of_fan[fan];
    }
  return static_cast<std::size_t>(std::count(split.begin(), split.end(), 1));
}

Orientation orient_consistently_in_place(IndexedMesh& mesh) {
  const std::vector<std::uint8_t> flips = consistent_flips(mesh, build_face_adjacency(mesh));
  Orientation result;
  if (flips.empty() && !mesh.triangles.empty()) {
    result.orientable = false;
    return result;
  }
  for (std::size_t f = 0; f < flips.size(); ++f)
    if (flips[f]) {
      std::swap(mesh.triangles[f][1], mesh.triangles[f][2]);
      ++result.flipped_faces;
    }
  return result;
}

std::size_t turn_outward_in_place(IndexedMesh& mesh) {
  std::size_t count = 0;
  const std::vector<std::uint32_t> component = face_components(mesh, &count);
  const std::vector<double> volume = component_signed_volumes_ml(mesh, component, count);
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f)
    if (volume[component[f]] < 0) std::swap(mesh.triangles[f][1], mesh.triangles[f][2]);
  return static_cast<std::size_t>(
      std::count_if(volume.begin(), volume.end(), [](double v) { return v < 0; }));
}

}  // namespace flexcast::repair
