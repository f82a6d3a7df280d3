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

/// `p` resampled at equal arc steps of about `step_mm`, its two ends kept, with the arc length of
/// every new point in `along`.
std::vector<Eigen::Vector3d> resample(const std::vector<Eigen::Vector3d>& p, double step_mm,
                                      std::vector<double>& along) {
  const double length = polyline_length(p);
  const auto segments = static_cast<std::size_t>(std::max(1.0, std::round(length / step_mm)));
  const double step = length / static_cast<double>(segments);
  std::vector<Eigen::Vector3d> out{p.front()};
  along.assign(1, 0.0);
  double walked = 0;  // arc length at p[i - 1]
  std::size_t i = 1;
  for (std::size_t s = 1; s < segments; ++s) {
    const double at = s * step;
    while (i + 1 < p.size() && walked + (p[i] - p[i - 1]).norm() < at)
      walked += (p[i] - p[i - 1]).norm(), ++i;
    const double segment = (p[i] - p[i - 1]).norm();
    const double f = segment > 0 ? std::clamp((at - walked) / segment, 0.0, 1.0) : 0.0;
    out.push_back(p[i - 1] + f * (p[i] - p[i - 1]));
    along.push_back(at);
  }
  out.push_back(p.back());
  along.push_back(length);
  return out;
}

/// The band of one cut as a mesh of its own, with the closest point of its faces: anywhere in the
/// band (for points on the surface), or reached over the surface from a face the point was on.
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
      local_.emplace(f, static_cast<std::uint32_t>(band_.triangles.size()));
      band_.triangles.push_back(t);
    }
    cell_mm_ = std::max(1e-6, 2 * edges / std::max<std::size_t>(1, 3 * faces.size()));
    grid_.emplace(band_, cell_mm_);
    std::vector<std::vector<std::uint32_t>> faces_of_vertex(band_.positions.size());
    for (std::uint32_t f = 0; f < band_.triangles.size(); ++f)
      for (std::uint32_t v : band_.triangles[f]) faces_of_vertex[v].push_back(f);
    around_.resize(band_.triangles.size());
    for (std::uint32_t f = 0; f < band_.triangles.size(); ++f) {
      for (std::uint32_t v : band_.triangles[f])
        around_[f].insert(around_[f].end(), faces_of_vertex[v].begin(), faces_of_vertex[v].end());
      std::sort(around_[f].begin(), around_[f].end());
      around_[f].erase(std::unique(around_[f].begin(), around_[f].end()), around_[f].end());
    }
  }

  /// The closest point of the band to `p` (and its mesh face); `p` itself when none is near.
  std::pair<Eigen::Vector3d, std::uint32_t> project(const Eigen::Vector3d& p) const {
    const repair::ClosestHit hit = grid_->closest(p, 4 * cell_mm_);
    if (hit.face == kNone) return {p, kNone};
    return {hit.point, faces_[hit.face]};
  }

  /// The closest point to `p` found walking over the band from mesh face `from` (face to face
  /// across their corners, while a face nearer to `p` is next to the current one): a point moved
  /// off the surface comes back to the side it left, never to the far side of a part thinner
  /// than the move (the whole band when `from` is none of its faces).
  std::pair<Eigen::Vector3d, std::uint32_t> project_from(const Eigen::Vector3d& p,
                                                         std::uint32_t from) const {
    const auto start = local_.find(from);
    if (start == local_.end()) return project(p);
    std::uint32_t face = start->second;
    Eigen::Vector3d point = closest_on(p, face);
    for (bool moved = true; moved;) {
      moved = false;
      for (std::uint32_t g : around_[face]) {
        const Eigen::Vector3d q = closest_on(p, g);
        if ((q - p).squaredNorm() < (point - p).squaredNorm() - 1e-18)
          point = q, face = g, moved = true;
      }
    }
    return {point, faces_[face]};
  }

 private:
  Eigen::Vector3d closest_on(const Eigen::Vector3d& p, std::uint32_t f) const {
    const Triangle& t = band_.triangles[f];
    return repair::closest_point_on_triangle(p, band_.positions[t[0]], band_.positions[t[1]],
                                             band_.positions[t[2]]);
  }

  const std::vector<std::uint32_t>& faces_;
  IndexedMesh band_;
  double cell_mm_ = 1;
  std::optional<repair::ClosestTriangleGrid> grid_;
  std::unordered_map<std::uint32_t, std::uint32_t> local_;  // mesh face -> band face
  std::vector<std::vector<std::uint32_t>> around_;          // band faces sharing a corner with each
};

// `v` without its component along the normal of mesh face `f` (`v` itself when f is kNone or
// degenerate): a move over the surface.
Eigen::Vector3d along_face(const IndexedMesh& mesh, std::uint32_t f, const Eigen::Vector3d& v) {
  if (f == kNone) return v;
  const Triangle& t = mesh.triangles[f];
  const Eigen::Vector3d n = (mesh.positions[t[1]] - mesh.positions[t[0]])
                                .cross(mesh.positions[t[2]] - mesh.positions[t[0]]);
  const double n2 = n.squaredNorm();
  return n2 > 0 ? Eigen::Vector3d(v - v.dot(n) / n2 * n) : v;
}

// True when mesh faces f and g are one face or share a corner (or either is unknown, kNone): a
// chord between points on them runs along the surface.
bool touching(const IndexedMesh& mesh, std::uint32_t f, std::uint32_t g) {
  if (f == kNone || g == kNone || f == g) return true;
  for (std::uint32_t u : mesh.triangles[f])
    for (std::uint32_t w : mesh.triangles[g])
      if (u == w) return true;
  return false;
}

// A curve's points on the surface, with the face under each.
struct SurfacePoints {
  std::vector<Eigen::Vector3d> p;
  std::vector<std::uint32_t> face;
};

// `c` resampled every `step_mm` and put back on the band, each new point from the face under the
// nearer end of the chord it came from; where two consecutive new points lie on faces that do not
// touch (the resampling stepped over a rim narrower than the step), the old points between them
// are kept, so that the curve still goes round the rim rather than through the part.
SurfacePoints resample_on_band(const IndexedMesh& mesh, const SurfacePoints& c, double step_mm,
                               const Band& band) {
  std::vector<double> along;
  const std::vector<Eigen::Vector3d> q = resample(c.p, step_mm, along);
  std::vector<double> old_along{0.0};
  for (std::size_t i = 1; i < c.p.size(); ++i)
    old_along.push_back(old_along.back() + (c.p[i] - c.p[i - 1]).norm());
  SurfacePoints out;
  std::size_t j = 0;  // first old point after the current new one
  for (std::size_t k = 0; k < q.size(); ++k) {
    while (j + 1 < c.p.size() && old_along[j] <= along[k]) ++j;
    const std::size_t nearer =
        j > 0 && along[k] - old_along[j - 1] < old_along[j] - along[k] ? j - 1 : j;
    const auto [point, face] = k == 0 || k + 1 == q.size()
                                   ? std::pair{q[k], c.face[k == 0 ? 0 : c.p.size() - 1]}
                                   : band.project_from(q[k], c.face[nearer]);
    if (k > 0 && !touching(mesh, out.face.back(), face))
      for (std::size_t i = 0; i < c.p.size(); ++i)
        if (old_along[i] > along[k - 1] && old_along[i] < along[k])
          out.p.push_back(c.p[i]), out.face.push_back(c.face[i]);
    out.p.push_back(point);
    out.face.push_back(face);
  }
  return out;
}

// One Laplacian step of the inner points of `c` (of every point of a closed loop), each along the
// face it is on and put back on the band over the surface from there; a point stays where it was
// when its new face would not touch its neighbours' (the chord to them would leave the surface).
void shorten(const IndexedMesh& mesh, const Band& band, bool closed, double weight,
             SurfacePoints& c) {
  const std::size_t n = c.p.size() - 1;
  std::vector<Eigen::Vector3d> next = c.p;
  for (std::size_t i = closed ? 0 : 1; i < n; ++i) {
    const std::size_t before = i == 0 ? n - 1 : i - 1;
    const Eigen::Vector3d pull = weight * (0.5 * (c.p[before] + c.p[i + 1]) - c.p[i]);
    const auto [point, face] =
        band.project_from(c.p[i] + along_face(mesh, c.face[i], pull), c.face[i]);
    const std::uint32_t after = closed && i + 1 == n ? c.face[0] : c.face[i + 1];
    if (!touching(mesh, c.face[before], face) || !touching(mesh, face, after)) continue;
    next[i] = point;
    c.face[i] = face;  // before, of the next point, is this one's new face
  }
  if (closed) next[n] = next[0], c.face[n] = c.face[0];
  c.p = std::move(next);
}

// Curve shortening of one staircase inside its band: Laplacian steps over the surface (shorten),
// resampled every few steps (resample_on_band). Pulled straight in space, a curve round the rim
// of a part thinner than its step (the fish's forked tail) went through the part, from one side
// to the other, and the slot along it split nothing there (issue 23).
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
  SurfacePoints c;
  std::vector<double> along;
  for (std::uint32_t v : line.vertices) c.p.push_back(mesh.positions[v]);
  c.p = resample(c.p, step_mm, along);  // on the staircase's edges: on the surface
  for (Eigen::Vector3d& x : c.p) c.face.push_back(band.project(x).second);
  for (int step = 0; step < o.iterations && c.p.size() > 2; ++step) {
    if (step > 0 && step % o.resample_every == 0) c = resample_on_band(mesh, c, step_mm, band);
    if (c.p.size() > 2) shorten(mesh, band, closed, o.weight, c);
  }
  curve.points_mm = std::move(c.p);
  curve.face = std::move(c.face);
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
