#include "planner/unfolder/cut_smoothing.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <map>
#include <optional>
#include <tuple>
#include <unordered_map>
#include <utility>

#include "planner/errors.h"
#include "planner/mesh/disjoint_sets.h"
#include "planner/mesh/edge_key.h"
#include "planner/repair/closest_triangle.h"

namespace flexcast {
namespace {

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

/// The faces across each edge of every face (kNone on an open edge).
std::vector<std::array<std::uint32_t, 3>> face_neighbours(const IndexedMesh& mesh) {
  std::vector<std::array<std::uint32_t, 3>> out(mesh.triangles.size(), {kNone, kNone, kNone});
  std::unordered_map<std::uint64_t, std::pair<std::uint32_t, int>> first;
  for (std::uint32_t f = 0; f < mesh.triangles.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      const Triangle& t = mesh.triangles[f];
      const auto [it, added] = first.try_emplace(edge_key(t[k], t[(k + 1) % 3]), f, k);
      if (added) continue;
      out[f][k] = it->second.first;
      out[it->second.first][it->second.second] = f;
    }
  return out;
}

// The band of every polyline: its side faces, then breadth first through faces of its two patches
// not yet claimed by another band, out to `rings` rings.
std::vector<std::vector<std::uint32_t>> cut_bands(const IndexedMesh& mesh,
                                                  const std::vector<std::int32_t>& labels,
                                                  const CutGraph& graph, int rings) {
  const std::vector<std::array<std::uint32_t, 3>> neighbours = face_neighbours(mesh);
  std::vector<std::uint32_t> owner(mesh.triangles.size(), kNone);
  std::vector<int> ring(mesh.triangles.size(), 0);
  std::vector<std::vector<std::uint32_t>> bands(graph.polylines.size());
  std::deque<std::uint32_t> queue;
  for (std::uint32_t k = 0; k < graph.polylines.size(); ++k)
    for (std::uint32_t f : graph.polylines[k].side_faces) {
      bands[k].push_back(f);
      if (owner[f] != kNone) continue;
      owner[f] = k;
      queue.push_back(f);
    }
  while (!queue.empty()) {
    const std::uint32_t f = queue.front();
    queue.pop_front();
    if (ring[f] >= rings) continue;
    const auto& patches = graph.polylines[owner[f]].patches;
    for (std::uint32_t g : neighbours[f]) {
      if (g == kNone || owner[g] != kNone) continue;
      if (labels[g] != patches[0] && labels[g] != patches[1]) continue;
      owner[g] = owner[f];
      ring[g] = ring[f] + 1;
      bands[owner[f]].push_back(g);
      queue.push_back(g);
    }
  }
  return bands;
}

double polyline_length(const std::vector<Eigen::Vector3d>& p) {
  double length = 0;
  for (std::size_t i = 1; i < p.size(); ++i) length += (p[i] - p[i - 1]).norm();
  return length;
}

/// `p` resampled at equal arc steps of about `step_mm`, its two ends kept.
std::vector<Eigen::Vector3d> resample(const std::vector<Eigen::Vector3d>& p, double step_mm) {
  const double length = polyline_length(p);
  const auto segments = static_cast<std::size_t>(std::max(1.0, std::round(length / step_mm)));
  const double step = length / static_cast<double>(segments);
  std::vector<Eigen::Vector3d> out{p.front()};
  double along = 0;  // arc length at p[i - 1]
  std::size_t i = 1;
  for (std::size_t s = 1; s < segments; ++s) {
    const double at = s * step;
    while (i + 1 < p.size() && along + (p[i] - p[i - 1]).norm() < at)
      along += (p[i] - p[i - 1]).norm(), ++i;
    const double segment = (p[i] - p[i - 1]).norm();
    const double f = segment > 0 ? std::clamp((at - along) / segment, 0.0, 1.0) : 0.0;
    out.push_back(p[i - 1] + f * (p[i] - p[i - 1]));
  }
  out.push_back(p.back());
  return out;
}

/// The band of one cut as a mesh of its own, with the closest point of its faces.
class Band {
 public:
  Band(const IndexedMesh& mesh, const std::vector<std::uint32_t>& faces) : faces_(faces) {
    std::unordered_map<std::uint32_t, std::uint32_t> index;
    double edges = 0;
    for (std::uint32_t f : faces) {
      Triangle t{};
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t v = mesh.triangles[f][k];
        const auto [it, added] =
            index.try_emplace(v, static_cast<std::uint32_t>(band_.positions.size()));
        if (added) band_.positions.push_back(mesh.positions[v]);
        t[k] = it->second;
        edges += (mesh.positions[mesh.triangles[f][(k + 1) % 3]] - mesh.positions[v]).norm();
      }
      band_.triangles.push_back(t);
    }
    cell_mm_ = std::max(1e-6, 2 * edges / std::max<std::size_t>(1, 3 * faces.size()));
    grid_.emplace(band_, cell_mm_);
  }

  /// The closest point of the band to `p` (and its mesh face); `p` itself when none is near.
  std::pair<Eigen::Vector3d, std::uint32_t> project(const Eigen::Vector3d& p) const {
    const repair::ClosestHit hit = grid_->closest(p, 4 * cell_mm_);
    if (hit.face == kNone) return {p, kNone};
    return {hit.point, faces_[hit.face]};
  }

 private:
  const std::vector<std::uint32_t>& faces_;
  IndexedMesh band_;
  double cell_mm_ = 1;
  std::optional<repair::ClosestTriangleGrid> grid_;
};

// Curve shortening of one staircase inside its band: Laplacian steps of the inner points (of
// every point on a closed loop), each put back on the band, resampled every few steps.
SmoothCurve smooth_one(const IndexedMesh& mesh, const CutPolyline& line, const Band& band,
                       double step_mm, const CutSmoothingOptions& o) {
  SmoothCurve curve;
  curve.patches = line.patches;
  curve.end_vertices = {line.vertices.front(), line.vertices.back()};
  curve.side_faces = line.edge_faces.front();
  const Triangle& t = mesh.triangles[curve.side_faces[0]];
  for (int k = 0; k < 3; ++k)  // the face with the edge as first -> second vertex is on its left
    if (t[k] == line.vertices[1] && t[(k + 1) % 3] == line.vertices[0])
      std::swap(curve.side_faces[0], curve.side_faces[1]);
  const bool closed = line.vertices.front() == line.vertices.back();
  std::vector<Eigen::Vector3d> p;
  for (std::uint32_t v : line.vertices) p.push_back(mesh.positions[v]);
  std::vector<std::uint32_t> face;
  const auto put_on_band = [&](std::vector<Eigen::Vector3d>& points) {
    face.assign(points.size(), kNone);
    for (std::size_t i = 0; i < points.size(); ++i)
      std::tie(points[i], face[i]) = band.project(points[i]);
  };
  p = resample(p, step_mm);
  put_on_band(p);
  for (int step = 0; step < o.iterations; ++step) {
    if (step > 0 && step % o.resample_every == 0) {
      p = resample(p, step_mm);
      put_on_band(p);
    }
    const std::size_t n = p.size() - 1;
    if (n < 2) break;
    std::vector<Eigen::Vector3d> next = p;
    for (std::size_t i = closed ? 0 : 1; i < n; ++i) {
      const Eigen::Vector3d& before = p[i == 0 ? n - 1 : i - 1];
      const Eigen::Vector3d moved = p[i] + o.weight * (0.5 * (before + p[i + 1]) - p[i]);
      std::tie(next[i], face[i]) = band.project(moved);
    }
    if (closed) next[n] = next[0], face[n] = face[0];
    p = std::move(next);
  }
  curve.points_mm = std::move(p);
  curve.face = std::move(face);
  curve.length_mm = polyline_length(curve.points_mm);
  return curve;
}

/// Closest point of segment [a, b] to `p`.
Eigen::Vector3d closest_on_segment(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                   const Eigen::Vector3d& b) {
  const Eigen::Vector3d e = b - a;
  const double len2 = e.squaredNorm();
  return len2 > 0 ? Eigen::Vector3d(a + std::clamp((p - a).dot(e) / len2, 0.0, 1.0) * e) : a;
}

// The piece of the side of `curve` (between `pieces`) face f's centre lies on: left (outward
// normal x direction of the curve) or right; -1 when the side says nothing: f is not in one of the
// two pieces, farther from the curve than its longest edge, or beyond one of its ends.
std::int32_t side_piece(const IndexedMesh& mesh, const SmoothCurve& curve,
                        const std::array<std::int32_t, 2>& pieces, std::int32_t piece,
                        std::uint32_t f) {
  if (piece != pieces[0] && piece != pieces[1]) return -1;
  const std::vector<Eigen::Vector3d>& p = curve.points_mm;
  const Triangle& t = mesh.triangles[f];
  const Eigen::Vector3d a = mesh.positions[t[0]], b = mesh.positions[t[1]],
                        c = mesh.positions[t[2]];
  const Eigen::Vector3d centre = (a + b + c) / 3, normal = (b - a).cross(c - a);
  double best = std::numeric_limits<double>::infinity(), side = 0;
  Eigen::Vector3d nearest = centre;
  for (std::size_t i = 1; i < p.size(); ++i) {
    const Eigen::Vector3d q = closest_on_segment(centre, p[i - 1], p[i]);
    if (const double d = (centre - q).squaredNorm(); d < best)
      best = d, side = (centre - q).dot(normal.cross(p[i] - p[i - 1])), nearest = q;
  }
  const double reach = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
  if (side == 0 || best > reach * reach || nearest == p.front() || nearest == p.back()) return -1;
  return side > 0 ? pieces[0] : pieces[1];
}

// The faces a curve runs over: those under its points; where two consecutive points lie on faces
// that share no edge, every face round the vertices the two share (or round every vertex of both,
// when they share none), which the chord between them may cross; and every face round an end at a
// mesh vertex (a junction), where the curve leaves the vertex into one of them.
void mark_crossed(const IndexedMesh& mesh,
                  const std::vector<std::vector<std::uint32_t>>& faces_of_vertex,
                  const SmoothCurve& curve, std::vector<char>& crossed) {
  const auto ring = [&](std::uint32_t v) {
    for (std::uint32_t g : faces_of_vertex[v]) crossed[g] = 1;
  };
  const std::vector<std::uint32_t>& face = curve.face;
  for (std::size_t i = 0; i < face.size(); ++i) {
    if (face[i] == kNone) continue;
    crossed[face[i]] = 1;
    if (i == 0 || face[i - 1] == kNone || face[i - 1] == face[i]) continue;
    const Triangle &ta = mesh.triangles[face[i - 1]], &tb = mesh.triangles[face[i]];
    std::vector<std::uint32_t> shared;
    for (std::uint32_t u : ta)
      if (std::find(tb.begin(), tb.end(), u) != tb.end()) shared.push_back(u);
    if (shared.size() == 2) continue;
    for (std::uint32_t u : shared) ring(u);
    if (shared.empty())
      for (const Triangle* t : {&ta, &tb})
        for (std::uint32_t u : *t) ring(u);
  }
  if (curve.end_vertices[0] != curve.end_vertices[1])  // a closed loop's seam is no junction
    for (std::uint32_t v : curve.end_vertices) ring(v);
}

// Faces without a piece (-1) take the most common piece of their neighbours, in rings from the
// faces that have one; faces that no piece reaches stay -1.
void fill_from_neighbours(const std::vector<std::array<std::uint32_t, 3>>& neighbours,
                          std::vector<std::int32_t>& piece) {
  for (bool changed = true; changed;) {
    changed = false;
    std::vector<std::int32_t> next = piece;
    for (std::size_t f = 0; f < piece.size(); ++f) {
      if (piece[f] >= 0) continue;
      std::array<std::int32_t, 3> around{-1, -1, -1};
      for (int k = 0; k < 3; ++k)
        if (neighbours[f][k] != kNone) around[k] = piece[neighbours[f][k]];
      const std::int32_t pick = around[1] >= 0 && around[1] == around[2] ? around[1]
                                : around[0] >= 0                         ? around[0]
                                : around[1] >= 0                         ? around[1]
                                                                         : around[2];
      if (pick >= 0) next[f] = pick, changed = true;
    }
    piece = std::move(next);
  }
}

// The pieces follow the curves (issue 17): the faces no kept curve runs over fall into regions
// the curves separate (connected across the edges between two such faces); each region takes the
// piece most of its faces vote for: a face outside every kept curve's band its own piece (no
// curve moved past it), a face beside a curve within one of its edges the piece of its side. A
// face a curve runs over takes the piece of its side, or else of its neighbours.
void follow_curves(const IndexedMesh& mesh, const CutSmoothing& smoothing,
                   const std::vector<std::uint32_t>& kept, std::vector<std::int32_t>& piece) {
  const std::size_t n = mesh.triangles.size();
  std::vector<std::vector<std::uint32_t>> faces_of_vertex(mesh.positions.size());
  for (std::uint32_t f = 0; f < n; ++f)
    for (std::uint32_t v : mesh.triangles[f]) faces_of_vertex[v].push_back(f);
  std::vector<char> crossed(n, 0), in_band(n, 0);
  std::vector<std::array<std::int32_t, 2>> sides;  // pieces left and right, before any relabel
  std::vector<std::vector<std::size_t>> curves_of_face(n);
  for (std::size_t i = 0; i < kept.size(); ++i) {
    const SmoothCurve& curve = smoothing.curves.at(kept[i]);
    sides.push_back({piece[curve.side_faces[0]], piece[curve.side_faces[1]]});
    if (sides[i][0] == sides[i][1]) continue;  // a cut inside one piece separates nothing
    mark_crossed(mesh, faces_of_vertex, curve, crossed);
    for (std::uint32_t f : curve.band) in_band[f] = 1, curves_of_face[f].push_back(i);
  }
  const std::vector<std::array<std::uint32_t, 3>> neighbours = face_neighbours(mesh);
  DisjointSets regions(static_cast<std::uint32_t>(n));
  for (std::uint32_t f = 0; f < n; ++f)
    for (std::uint32_t g : neighbours[f])
      if (g != kNone && !crossed[f] && !crossed[g]) regions.unite(f, g);
  const auto side_of = [&](std::uint32_t f) {  // the side of the first curve that says one
    for (std::size_t i : curves_of_face[f])
      if (const std::int32_t s = side_piece(mesh, smoothing.curves[kept[i]], sides[i], piece[f], f);
          s >= 0)
        return s;
    return -1;
  };
  std::map<std::uint32_t, std::map<std::int32_t, std::size_t>> votes;
  for (std::uint32_t f = 0; f < n; ++f) {
    if (crossed[f]) continue;
    const std::int32_t vote = in_band[f] ? side_of(f) : piece[f];
    if (vote >= 0) ++votes[regions.find(f)][vote];
  }
  std::vector<std::int32_t> next(n, -1);
  for (std::uint32_t f = 0; f < n; ++f) {
    if (crossed[f]) {
      next[f] = side_of(f);
      continue;
    }
    const auto it = votes.find(regions.find(f));
    if (it == votes.end()) continue;
    next[f] =
        std::max_element(it->second.begin(), it->second.end(), [](const auto& a, const auto& b) {
          return a.second < b.second;
        })->first;
  }
  fill_from_neighbours(neighbours, next);
  for (std::uint32_t f = 0; f < n; ++f)
    if (next[f] >= 0) piece[f] = next[f];
}

}  // namespace

CutSmoothing smooth_cut_curves(const IndexedMesh& mesh_mm,
                               const std::vector<std::int32_t>& patch_of_face,
                               const CutGraph& graph, const CutSmoothingOptions& options) {
  if (!(options.step_mm >= 0)) throw UsageError("cut smoothing: step_mm must be >= 0");
  if (options.iterations < 0 || options.resample_every < 1 || options.band_rings < 0)
    throw UsageError("cut smoothing: iterations and band_rings must be >= 0, resample_every >= 1");
  if (!(options.weight > 0 && options.weight <= 1))
    throw UsageError("cut smoothing: weight must be in (0, 1]");
  if (patch_of_face.size() != mesh_mm.triangles.size())
    throw InvalidMesh("cut smoothing: " + std::to_string(patch_of_face.size()) +
                      " patch labels for " + std::to_string(mesh_mm.triangles.size()) + " faces");
  CutSmoothing out;
  out.step_mm = options.step_mm > 0 ? options.step_mm : 0.5 * repair::mean_edge_length_mm(mesh_mm);
  if (!(out.step_mm > 0)) throw InvalidMesh("cut smoothing: the mesh has no edge length");
  const std::vector<std::vector<std::uint32_t>> bands =
      cut_bands(mesh_mm, patch_of_face, graph, options.band_rings);
  out.curves.resize(graph.polylines.size());
  tbb::parallel_for(std::size_t{0}, graph.polylines.size(), [&](std::size_t k) {
    const Band band(mesh_mm, bands[k]);
    out.curves[k] = smooth_one(mesh_mm, graph.polylines[k], band, out.step_mm, options);
    out.curves[k].band = bands[k];
  });
  return out;
}

void use_smooth_cuts(const IndexedMesh& mesh_mm, const CutSmoothing& smoothing,
                     const std::vector<std::uint32_t>& kept_polylines, CutLayout& layout) {
  if (kept_polylines.size() != layout.cuts.size())
    throw InvalidMesh("cut smoothing: " + std::to_string(kept_polylines.size()) +
                      " kept polylines for " + std::to_string(layout.cuts.size()) + " cuts");
  layout.staircase_tortuosity = cut_tortuosity(layout.cuts);
  layout.total_cut_length_mm = 0;
  for (std::size_t i = 0; i < layout.cuts.size(); ++i) {
    Cut& cut = layout.cuts[i];
    const SmoothCurve& curve = smoothing.curves.at(kept_polylines[i]);
    cut.staircase_vertices = std::move(cut.vertices);
    cut.points_mm = curve.points_mm;
    cut.vertices.assign(curve.points_mm.size(), kNoCutVertex);
    if (curve.end_vertices[0] != curve.end_vertices[1]) {  // a closed loop's seam moved
      cut.vertices.front() = curve.end_vertices[0];
      cut.vertices.back() = curve.end_vertices[1];
    }
    cut.faces = curve.face;
    cut.length_mm = curve.length_mm;
    layout.total_cut_length_mm += cut.length_mm;
  }
  layout.tortuosity = cut_tortuosity(layout.cuts);
  if (layout.piece_of_face.size() != mesh_mm.triangles.size()) return;
  follow_curves(mesh_mm, smoothing, kept_polylines, layout.piece_of_face);
}

BorderProjection border_projection(const CutSmoothing& smoothing) {
  std::map<std::pair<std::int32_t, std::int32_t>, std::vector<const SmoothCurve*>> by_pair;
  for (const SmoothCurve& c : smoothing.curves)
    by_pair[{std::min(c.patches[0], c.patches[1]), std::max(c.patches[0], c.patches[1])}].push_back(
        &c);
  return [by_pair = std::move(by_pair)](std::int32_t a, std::int32_t b,
                                        const Eigen::Vector3d& p) -> Eigen::Vector3d {
    const auto it = by_pair.find({a, b});
    if (it == by_pair.end()) return p;
    Eigen::Vector3d best = p;
    double best_d = std::numeric_limits<double>::infinity();
    for (const SmoothCurve* c : it->second)
      for (std::size_t i = 1; i < c->points_mm.size(); ++i) {
        const Eigen::Vector3d q = closest_on_segment(p, c->points_mm[i - 1], c->points_mm[i]);
        if (const double d = (q - p).squaredNorm(); d < best_d) best_d = d, best = q;
      }
    return best;
  };
}

}  // namespace flexcast
