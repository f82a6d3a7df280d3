#include "planner/moldgen/mold_check.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <numeric>
#include <queue>
#include <unordered_map>

#include "planner/mesh/disjoint_sets.h"
#include "planner/mesh/edge_key.h"
#include "planner/moldgen/mold_geometry.h"

namespace flexcast {
namespace {

using mold_detail::closest_on_triangle;
using mold_detail::inflate;
using mold_detail::PrimitiveGrid;

// Nearest face of a mesh to a point within `reach_mm` of it (a hash grid of face boxes).
class FaceLocator {
 public:
  FaceLocator(const IndexedMesh& mesh, double reach_mm)
      : mesh_(mesh), grid_(std::max(1.0, 2 * reach_mm)) {
    for (std::uint32_t f = 0; f < mesh.triangles.size(); ++f) {
      const Triangle& t = mesh.triangles[f];
      const Eigen::Vector3d &a = mesh.positions[t[0]], &b = mesh.positions[t[1]],
                            &c = mesh.positions[t[2]];
      grid_.insert(inflate({a.cwiseMin(b).cwiseMin(c), a.cwiseMax(b).cwiseMax(c)}, reach_mm), f);
    }
  }
  std::int64_t nearest(const Eigen::Vector3d& p) const {
    const std::vector<std::uint32_t>* near = grid_.near(p);
    if (!near) return -1;
    double best = std::numeric_limits<double>::max(), best_facing = 0;
    std::int64_t face = -1;
    for (std::uint32_t f : *near) {
      const Triangle& t = mesh_.triangles[f];
      const Eigen::Vector3d &a = mesh_.positions[t[0]], &b = mesh_.positions[t[1]],
                            &c = mesh_.positions[t[2]];
      Eigen::Vector3d w;
      const double d = (p - closest_on_triangle(p, a, b, c, &w)).squaredNorm();
      // Above a convex edge or corner several faces are nearest (at the edge): the one whose
      // plane faces p most is the side p is on.
      const double facing = (b - a).cross(c - a).normalized().dot(p - a);
      const bool tie = std::abs(d - best) <= 1e-9 * (1 + best);
      if ((d < best && !tie) || (tie && facing > best_facing))
        best = std::min(best, d), best_facing = facing, face = f;
    }
    return face;
  }

 private:
  const IndexedMesh& mesh_;
  PrimitiveGrid grid_;
};

std::vector<std::uint32_t> vertex_components(const IndexedMesh& mesh, std::size_t* count) {
  DisjointSets sets(mesh.positions.size());
  for (const Triangle& t : mesh.triangles) {
    sets.unite(t[0], t[1]);
    sets.unite(t[0], t[2]);
  }
  std::vector<std::uint32_t> label(mesh.positions.size(), 0);
  std::unordered_map<std::uint32_t, std::uint32_t> index;
  for (const Triangle& t : mesh.triangles)
    index.emplace(sets.find(t[0]), static_cast<std::uint32_t>(index.size()));
  for (std::uint32_t v = 0; v < mesh.positions.size(); ++v) {
    const auto it = index.find(sets.find(v));
    label[v] = it == index.end() ? std::numeric_limits<std::uint32_t>::max() : it->second;
  }
  *count = index.size();
  return label;
}

double corner_angle(const IndexedMesh& m, const Triangle& t, int k) {
  const Eigen::Vector3d e1 = m.positions[t[(k + 1) % 3]] - m.positions[t[k]];
  const Eigen::Vector3d e2 = m.positions[t[(k + 2) % 3]] - m.positions[t[k]];
  return std::atan2(e1.cross(e2).norm(), e1.dot(e2));
}

// Steiner terms per piece: area, integrated mean curvature (edges), Gaussian curvature (vertices).
void curvature_terms(const IndexedMesh& m, const std::vector<std::int32_t>& piece,
                     std::size_t pieces, std::vector<double>* area, std::vector<double>* mean,
                     std::vector<double>* gauss) {
  area->assign(pieces, 0), mean->assign(pieces, 0), gauss->assign(pieces, 0);
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> faces_of_edge;
  std::vector<Eigen::Vector3d> normal(m.triangles.size());
  std::vector<double> angle_sum(m.positions.size(), 0);
  for (std::uint32_t f = 0; f < m.triangles.size(); ++f) {
    const Triangle& t = m.triangles[f];
    const Eigen::Vector3d n =
        (m.positions[t[1]] - m.positions[t[0]]).cross(m.positions[t[2]] - m.positions[t[0]]);
    (*area)[piece[f]] += 0.5 * n.norm();
    normal[f] = n.normalized();
    for (int k = 0; k < 3; ++k) {
      faces_of_edge[edge_key(t[k], t[(k + 1) % 3])].push_back(f);
      angle_sum[t[k]] += corner_angle(m, t, k);
    }
  }
  for (const auto& [key, faces] : faces_of_edge) {
    if (faces.size() != 2) continue;
    const Eigen::Vector3d a = m.positions[key >> 32], b = m.positions[key & 0xffffffffu];
    const Eigen::Vector3d &n0 = normal[faces[0]], &n1 = normal[faces[1]];
    const double angle = std::atan2(n0.cross(n1).norm(), n0.dot(n1));
    // Convex when the other face's far corner lies below this face's plane.
    const Triangle& t1 = m.triangles[faces[1]];
    Eigen::Vector3d far = m.positions[t1[0]];
    for (int k = 0; k < 3; ++k)
      if (t1[k] != (key >> 32) && t1[k] != (key & 0xffffffffu)) far = m.positions[t1[k]];
    const double sign = (far - a).dot(n0) <= 0 ? 1.0 : -1.0;
    for (std::uint32_t f : faces) (*mean)[piece[f]] += 0.25 * (b - a).norm() * sign * angle;
  }
  for (std::uint32_t f = 0; f < m.triangles.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t v = m.triangles[f][k];
      if (angle_sum[v] > 0)
        (*gauss)[piece[f]] += (2 * std::numbers::pi - angle_sum[v]) *
                              corner_angle(m, m.triangles[f], k) / angle_sum[v];
    }
}

// Shortest path over the mold's edges from the cavity vertices of the component's piece to each
// other piece's; where the path crosses over (its nearest object face changes piece) is where
// the pieces are joined through the wall. Appended as junctions.
void locate_wall_junctions(const IndexedMesh& mold, const std::vector<std::int32_t>& vote,
                           std::uint32_t component, const std::vector<std::uint32_t>& label,
                           const std::vector<std::int32_t>& piece, const FaceLocator& wall_locator,
                           MoldComponent* m) {
  const std::size_t n = mold.positions.size();
  std::vector<std::uint32_t> offset(n + 1, 0), next;
  for (const Triangle& t : mold.triangles)
    if (label[t[0]] == component)
      for (int k = 0; k < 3; ++k) offset[t[k] + 1] += 2;
  for (std::size_t i = 0; i < n; ++i) offset[i + 1] += offset[i];
  next.resize(offset[n]);
  std::vector<std::uint32_t> fill(offset.begin(), offset.end() - 1);
  for (const Triangle& t : mold.triangles)
    if (label[t[0]] == component)
      for (int k = 0; k < 3; ++k)
        next[fill[t[k]]++] = t[(k + 1) % 3], next[fill[t[k]]++] = t[(k + 2) % 3];
  std::vector<double> dist(n, std::numeric_limits<double>::infinity());
  std::vector<std::uint32_t> parent(n, std::numeric_limits<std::uint32_t>::max());
  using Item = std::pair<double, std::uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  for (std::uint32_t i = 0; i < n; ++i)
    if (label[i] == component && vote[i] == m->piece) dist[i] = 0, queue.push({0, i});
  std::map<std::int32_t, std::uint32_t> reached;  // other piece -> its first vertex reached
  while (!queue.empty()) {
    const auto [d, i] = queue.top();
    queue.pop();
    if (d > dist[i]) continue;
    if (vote[i] >= 0 && vote[i] != m->piece && !reached.count(vote[i])) reached[vote[i]] = i;
    for (std::uint32_t e = offset[i]; e < offset[i + 1]; ++e) {
      const std::uint32_t j = next[e];
      const double dj = d + (mold.positions[j] - mold.positions[i]).norm();
      if (dj < dist[j]) dist[j] = dj, parent[j] = i, queue.push({dj, j});
    }
  }
  // On the path back from the other piece, the first vertex whose nearest object face is no
  // longer on that piece: where the path crosses over the cut.
  for (const auto& [other, end] : reached) {
    Eigen::Vector3d crossing = mold.positions[end];
    for (std::uint32_t i = end; parent[i] != std::numeric_limits<std::uint32_t>::max();
         i = parent[i]) {
      const std::int64_t f = wall_locator.nearest(mold.positions[parent[i]]);
      if (f >= 0 && piece[f] != other) {
        crossing = 0.5 * (mold.positions[i] + mold.positions[parent[i]]);
        break;
      }
    }
    m->junctions_mm.push_back(crossing);
    m->junction_edges.push_back(0);
  }
}

}  // namespace

std::vector<std::int32_t> piece_of_faces(const IndexedMesh& mesh_mm, const CutLayout& layout) {
  if (layout.piece_of_face.size() == mesh_mm.triangles.size()) return layout.piece_of_face;
  return std::vector<std::int32_t>(mesh_mm.triangles.size(), 0);
}

std::vector<CutOpening> measure_cut_openings(const CutLayout& layout,
                                             const std::vector<SheetProbe>& probes,
                                             const std::vector<double>& values) {
  std::vector<CutOpening> out;
  std::map<std::uint32_t, std::size_t> index;
  for (const Cut& cut : layout.cuts) {
    index[cut.id] = out.size();
    out.push_back({cut.id, cut.length_mm});
  }
  std::map<std::pair<std::uint32_t, double>, bool>
      open_at;  // (cut, arc length) -> open at every depth
  for (std::size_t i = 0; i < probes.size(); ++i) {
    const SheetProbe& p = probes[i];
    const bool open = values[i] > 0;
    auto [it, added] = open_at.emplace(std::make_pair(p.cut, p.along_mm), open);
    if (!added) it->second = it->second && open;
    CutOpening& c = out[index.at(p.cut)];
    if (!open && !c.closed_somewhere) {
      c.closed_somewhere = true;
      c.first_closed_along_mm = p.along_mm;
      c.first_closed_depth_fraction = p.depth_fraction;
      c.first_closed_point_mm = p.point_mm;
    }
  }
  std::map<std::uint32_t, std::pair<std::size_t, std::size_t>> counts;  // open, all stations
  for (const auto& [key, open] : open_at) {
    auto& c = counts[key.first];
    c.first += open ? 1 : 0;
    ++c.second;
  }
  for (CutOpening& c : out) {
    const auto it = counts.find(c.cut);
    if (it != counts.end() && it->second.second > 0)
      c.open_length_mm = c.length_mm * static_cast<double>(it->second.first) /
                         static_cast<double>(it->second.second);
  }
  return out;
}

std::vector<MoldComponent> attribute_components(const IndexedMesh& mold, const IndexedMesh& mesh_mm,
                                                const CutLayout& layout,
                                                const DistanceField& field) {
  std::size_t count = 0;
  const std::vector<std::uint32_t> label = vertex_components(mold, &count);
  std::vector<MoldComponent> out(count);
  std::vector<std::size_t> vertices(count, 0);
  for (const Triangle& t : mold.triangles)
    out[label[t[0]]].volume_ml +=
        mold.positions[t[0]].dot(mold.positions[t[1]].cross(mold.positions[t[2]])) / 6000.0;
  const std::vector<std::int32_t> piece = piece_of_faces(mesh_mm, layout);
  const std::int32_t pieces = piece.empty() ? 1 : *std::max_element(piece.begin(), piece.end()) + 1;
  const double v = field.voxel_mm();
  const FaceLocator locator(mesh_mm, 2 * v);
  std::vector<std::vector<std::size_t>> votes(count, std::vector<std::size_t>(pieces, 0));
  std::vector<std::vector<Eigen::Vector3d>> sample(count, std::vector<Eigen::Vector3d>(pieces));
  std::vector<std::int32_t> vote(mold.positions.size(), -1);  // piece under each cavity vertex
  std::vector<bool> crossed(mesh_mm.triangles.size(), false);  // a smooth cut runs across it
  for (const Cut& cut : layout.cuts)
    for (std::uint32_t f : cut.faces)
      if (f < crossed.size()) crossed[f] = true;
  for (std::uint32_t i = 0; i < mold.positions.size(); ++i) {
    const std::uint32_t c = label[i];
    if (c >= count) continue;
    out[c].centroid_mm += mold.positions[i];
    ++vertices[c];
    if (std::abs(field.signed_distance_mm(mold.positions[i])) > 0.5 * v) continue;
    const std::int64_t f = locator.nearest(mold.positions[i]);
    if (f < 0 || crossed[f]) continue;  // a crossed face is in both pieces: no vote
    vote[i] = piece[f];
    ++votes[c][piece[f]];
    sample[c][piece[f]] = mold.positions[i];
  }
  for (const Triangle& t : mold.triangles)  // each edge once: from its lower-numbered end
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = t[k], b = t[(k + 1) % 3];
      if (a > b || vote[a] < 0 || vote[b] < 0 || vote[a] == vote[b]) continue;
      MoldComponent& m = out[label[a]];
      const Eigen::Vector3d mid = 0.5 * (mold.positions[a] + mold.positions[b]);
      std::size_t j = 0;
      while (j < m.junctions_mm.size() && (m.junctions_mm[j] - mid).norm() > 2.0) ++j;
      if (j == m.junctions_mm.size()) m.junctions_mm.push_back(mid), m.junction_edges.push_back(0);
      ++m.junction_edges[j];
    }
  for (std::size_t c = 0; c < count; ++c) {
    MoldComponent& m = out[c];
    if (vertices[c]) m.centroid_mm /= static_cast<double>(vertices[c]);
    m.inner_samples = std::accumulate(votes[c].begin(), votes[c].end(), std::size_t{0});
    if (m.inner_samples == 0) continue;
    m.piece = static_cast<std::int32_t>(std::max_element(votes[c].begin(), votes[c].end()) -
                                        votes[c].begin());
    for (std::int32_t k = 0; k < pieces; ++k)
      if (k != m.piece && votes[c][k] > 0) {
        m.other_piece_samples += votes[c][k];
        if (m.other_piece < 0 || votes[c][k] > votes[c][m.other_piece]) m.other_piece = k;
      }
    if (m.other_piece >= 0) m.other_piece_point_mm = sample[c][m.other_piece];
    if (m.other_piece >= 0 && m.junctions_mm.empty()) {
      const FaceLocator wall_locator(mesh_mm, field.voxel_mm() * 2 + 3.0);
      locate_wall_junctions(mold, vote, static_cast<std::uint32_t>(c), label, piece, wall_locator,
                            &m);
    }
  }
  std::sort(out.begin(), out.end(), [](const MoldComponent& a, const MoldComponent& b) {
    return a.volume_ml > b.volume_ml;
  });
  return out;
}

CutPlace nearest_cut_place(const CutLayout& layout, const Eigen::Vector3d& p) {
  CutPlace best;
  best.distance_mm = std::numeric_limits<double>::max();
  for (const Cut& cut : layout.cuts) {
    double along = 0;
    for (std::size_t i = 1; i < cut.points_mm.size(); ++i) {
      const Eigen::Vector3d a = cut.points_mm[i - 1], e = cut.points_mm[i] - a;
      const double len2 = e.squaredNorm();
      const double s = len2 > 0 ? std::clamp((p - a).dot(e) / len2, 0.0, 1.0) : 0.0;
      const double d = (p - a - s * e).norm();
      if (d < best.distance_mm) best = {cut.id, along + s * std::sqrt(len2), d};
      along += std::sqrt(len2);
    }
  }
  if (best.cut < 0) best.distance_mm = 0;
  return best;
}

std::vector<double> expected_piece_volumes_ml(const IndexedMesh& mesh_mm, const CutLayout& layout,
                                              double wall_mm, double slot_section_mm2,
                                              const std::vector<AttachedVolume>& attached) {
  const std::vector<std::int32_t> piece = piece_of_faces(mesh_mm, layout);
  const std::size_t pieces =
      piece.empty() ? 1
                    : static_cast<std::size_t>(*std::max_element(piece.begin(), piece.end()) + 1);
  std::vector<double> area, mean, gauss;
  curvature_terms(mesh_mm, piece, pieces, &area, &mean, &gauss);
  std::vector<double> mm3(pieces, 0);
  const double t = wall_mm;
  for (std::size_t k = 0; k < pieces; ++k)
    mm3[k] = area[k] * t + mean[k] * t * t + gauss[k] * t * t * t / 3;
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> faces_of_edge;
  for (std::uint32_t f = 0; f < mesh_mm.triangles.size(); ++f)
    for (int k = 0; k < 3; ++k)
      faces_of_edge[edge_key(mesh_mm.triangles[f][k], mesh_mm.triangles[f][(k + 1) % 3])].push_back(
          f);
  for (const Cut& cut : layout.cuts) {
    // A smooth cut's slot is shared out along the staircase it came from (where the faces change
    // piece), scaled to the curve's length.
    const std::vector<std::uint32_t>& chain =
        cut.staircase_vertices.empty() ? cut.vertices : cut.staircase_vertices;
    double chain_mm = 0;
    for (std::size_t i = 1; i < chain.size(); ++i)
      if (chain[i] < mesh_mm.positions.size() && chain[i - 1] < mesh_mm.positions.size())
        chain_mm += (mesh_mm.positions[chain[i]] - mesh_mm.positions[chain[i - 1]]).norm();
    const double scale =
        cut.staircase_vertices.empty() || chain_mm <= 0 ? 1 : cut.length_mm / chain_mm;
    for (std::size_t i = 1; i < chain.size(); ++i) {
      const auto it = faces_of_edge.find(edge_key(chain[i - 1], chain[i]));
      if (it == faces_of_edge.end()) continue;
      const double len = (mesh_mm.positions[chain[i]] - mesh_mm.positions[chain[i - 1]]).norm();
      for (std::uint32_t f : it->second) mm3[piece[f]] -= 0.5 * scale * len * slot_section_mm2;
    }
  }
  const FaceLocator locator(mesh_mm, 2 * wall_mm);
  for (const AttachedVolume& a : attached) {
    const std::int64_t f = locator.nearest(a.point_mm);
    if (f >= 0) mm3[piece[f]] += a.volume_mm3;
  }
  std::vector<double> ml;
  for (double v : mm3) ml.push_back(v / 1000.0);
  return ml;
}

}  // namespace flexcast
