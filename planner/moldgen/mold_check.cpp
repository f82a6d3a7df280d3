#include "planner/moldgen/mold_check.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <queue>
#include <unordered_map>
#include <unordered_set>

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include "planner/mesh/mesh_components.h"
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
  // Of the faces registered around `around` (p itself by default), the one nearest to p.
  std::int64_t nearest(const Eigen::Vector3d& p) const { return nearest(p, p); }
  std::int64_t nearest(const Eigen::Vector3d& p, const Eigen::Vector3d& around) const {
    const std::vector<std::uint32_t>* near = grid_.near(around);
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

// Cells of `points` x `points` x `points` lattice points `step_mm` apart, the cells a face's box
// grown by `reach_mm` touches: every point within reach of the surface lies in one of them.
int cell_points(double reach_mm, double step_mm) {
  return std::max(1, static_cast<int>(std::ceil(reach_mm / step_mm)));
}

std::vector<Eigen::Vector3i> wall_cells(const IndexedMesh& mesh, double reach_mm, double step_mm) {
  const double cell = cell_points(reach_mm, step_mm) * step_mm;
  std::unordered_set<std::int64_t> seen;
  std::vector<Eigen::Vector3i> out;
  for (const Triangle& t : mesh.triangles) {
    const Eigen::Vector3d &a = mesh.positions[t[0]], &b = mesh.positions[t[1]],
                          &c = mesh.positions[t[2]];
    const Eigen::Vector3d lo = (a.cwiseMin(b).cwiseMin(c).array() - reach_mm) / cell;
    const Eigen::Vector3d hi = (a.cwiseMax(b).cwiseMax(c).array() + reach_mm) / cell;
    for (int x = static_cast<int>(std::floor(lo.x())); x <= static_cast<int>(std::floor(hi.x()));
         ++x)
      for (int y = static_cast<int>(std::floor(lo.y())); y <= static_cast<int>(std::floor(hi.y()));
           ++y)
        for (int z = static_cast<int>(std::floor(lo.z()));
             z <= static_cast<int>(std::floor(hi.z())); ++z) {
          constexpr std::int64_t o = 1 << 20;
          if (seen.insert(((x + o) << 42) | ((y + o) << 21) | (z + o)).second)
            out.emplace_back(x, y, z);
        }
  }
  return out;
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
  std::vector<std::int32_t> vote(mold.positions.size(), -1);   // piece under each cavity vertex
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
                                              const DistanceField& field, double wall_mm,
                                              const CarvedField& carved,
                                              const std::vector<AttachedVolume>& attached) {
  const std::vector<std::int32_t> piece = piece_of_faces(mesh_mm, layout);
  const std::size_t pieces =
      piece.empty() ? 1
                    : static_cast<std::size_t>(*std::max_element(piece.begin(), piece.end()) + 1);
  const double v = field.voxel_mm(), step = 2 * v;
  const FaceLocator near_foot(mesh_mm, 4 * v), near_point(mesh_mm, wall_mm + 2 * step);
  tbb::enumerable_thread_specific<std::vector<double>> mm3(std::vector<double>(pieces, 0.0));
  const std::vector<Eigen::Vector3i> cells = wall_cells(mesh_mm, wall_mm + step, step);
  const int k = cell_points(wall_mm + step, step);
  tbb::parallel_for(std::size_t{0}, cells.size(), [&](std::size_t c) {
    std::vector<double>& local = mm3.local();
    for (int i = 0; i < k * k * k; ++i) {
      const Eigen::Vector3d p =
          step * (k * cells[c] + Eigen::Vector3i(i % k, (i / k) % k, i / (k * k))).cast<double>();
      const double phi = field.signed_distance_mm(p);
      if (phi < -step || phi > wall_mm + step) continue;
      const double solid = std::max({phi - wall_mm, -phi, carved(p, phi)});
      const double fraction = std::clamp(0.5 - solid / step, 0.0, 1.0);
      if (fraction <= 0) continue;
      // The faces around p's foot on the sampled surface, the nearest to p itself: at a knife
      // edge the sampled surface lies inside the fin, its foot as near to either side.
      std::int64_t f = near_foot.nearest(p, field.project_to_surface(p));
      if (f < 0) f = near_point.nearest(p);
      if (f >= 0) local[piece[f]] += fraction * step * step * step;
    }
  });
  std::vector<double> total(pieces, 0.0);
  for (const std::vector<double>& local : mm3)
    for (std::size_t j = 0; j < pieces; ++j) total[j] += local[j];
  const FaceLocator locator(mesh_mm, 2 * wall_mm);
  for (const AttachedVolume& a : attached) {
    const std::int64_t f = locator.nearest(a.point_mm);
    if (f >= 0) total[piece[f]] += a.volume_mm3;
  }
  for (double& x : total) x /= 1000.0;
  return total;
}

}  // namespace flexcast
