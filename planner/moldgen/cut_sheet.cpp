#include "planner/moldgen/cut_sheet.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <unordered_map>

#include "planner/errors.h"
#include "planner/mesh/edge_key.h"

namespace flexcast {

using mold_detail::closest_on_triangle;
using mold_detail::inflate;

namespace {

constexpr double kSubQuadMm = 0.5;  // sheet quads along the polyline, at most
constexpr double kSplitCos =
    0.0;  // the medial split where the nearest faces of two pieces are more than 90 degrees apart

// Unit normal of every edge: the mean of its two faces' normals.
std::unordered_map<std::uint64_t, Eigen::Vector3d> edge_normals(const IndexedMesh& mesh) {
  std::unordered_map<std::uint64_t, Eigen::Vector3d> out;
  for (const Triangle& t : mesh.triangles) {
    const Eigen::Vector3d n = (mesh.positions[t[1]] - mesh.positions[t[0]])
                                  .cross(mesh.positions[t[2]] - mesh.positions[t[0]]);
    if (n.norm() == 0) continue;
    for (int k = 0; k < 3; ++k)
      out.try_emplace(edge_key(t[k], t[(k + 1) % 3]), Eigen::Vector3d::Zero()).first->second +=
          n.normalized();
  }
  for (auto& [key, n] : out)
    if (n.norm() > 0) n.normalize();
  return out;
}
constexpr double kMaxFillAngle =
    0.75 * std::numbers::pi;  // sheets meeting at less get a sector fill

// Length of the cut polyline `p` from point v on through point j (v - 1 or v + 1) while it keeps
// within the angle of a fill (45 degrees) of its first segment: a leg runs to where the cut
// turns as sharply as a sector fill's sheets meet. On a staircase that is an edge or two; on a
// smooth curve, whose points are a fraction of a millimetre apart, it is its whole straight run.
double straight_run(const std::vector<Eigen::Vector3d>& p, std::size_t v, std::size_t j) {
  const Eigen::Vector3d first = (p[j] - p[v]).normalized();
  const double min_cos = std::cos(std::numbers::pi - kMaxFillAngle);
  double run = 0;
  for (std::size_t a = v, b = j; b<p.size(); a = b, b = b> v ? b + 1 : b - 1) {
    const Eigen::Vector3d segment = p[b] - p[a];
    if (segment.norm() > 0 && segment.normalized().dot(first) < min_cos) break;
    run += segment.norm();
  }
  return run;
}

}  // namespace

std::vector<Eigen::Vector3d> angle_weighted_normals(const IndexedMesh& mesh) {
  std::vector<Eigen::Vector3d> normals(mesh.positions.size(), Eigen::Vector3d::Zero());
  for (const Triangle& t : mesh.triangles) {
    const Eigen::Vector3d n = (mesh.positions[t[1]] - mesh.positions[t[0]])
                                  .cross(mesh.positions[t[2]] - mesh.positions[t[0]]);
    if (n.norm() == 0) continue;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d e1 = mesh.positions[t[(k + 1) % 3]] - mesh.positions[t[k]];
      const Eigen::Vector3d e2 = mesh.positions[t[(k + 2) % 3]] - mesh.positions[t[k]];
      const double angle = std::atan2(e1.cross(e2).norm(), e1.dot(e2));
      normals[t[k]] += angle * n.normalized();
    }
  }
  for (Eigen::Vector3d& n : normals)
    if (n.norm() > 0) n.normalize();
  return normals;
}

CutSheets::CutSheets(const IndexedMesh& mesh_mm, const CutLayout& layout,
                     const DistanceField& field, const Eigen::Vector3d& up,
                     const std::vector<SheetSocket>& sockets, const CutSheetOptions& options)
    : options_(options),
      up_(up.normalized()),
      sockets_(sockets),
      grid_(1.5),
      sector_grid_(2.0),
      face_grid_(1.0) {
  tan_half_ = std::tan(0.5 * options.angle_deg * std::numbers::pi / 180.0);
  max_half_width_ = half_width(options.wall_mm + options.voxel_mm);
  add_piece_faces(mesh_mm, layout);  // first: a ruling ends where the medial split takes over
  const std::vector<Eigen::Vector3d> normals = angle_weighted_normals(mesh_mm);
  const std::unordered_map<std::uint64_t, Eigen::Vector3d> edge_normal = edge_normals(mesh_mm);
  for (const Cut& cut : layout.cuts) {
    const auto direction_at = [&](std::size_t i) -> Eigen::Vector3d {
      if (i < cut.vertices.size() && cut.vertices[i] < normals.size())
        return normals[cut.vertices[i]];
      return field.gradient(cut.points_mm[i]);
    };
    std::vector<Ruling> rulings{make_ruling(cut.points_mm.front(), direction_at(0), field)};
    for (std::size_t i = 1; i < cut.points_mm.size(); ++i) {
      const Eigen::Vector3d a = cut.points_mm[i - 1], b = cut.points_mm[i];
      const Eigen::Vector3d da = direction_at(i - 1), db = direction_at(i);
      Eigen::Vector3d mid = (da + db).normalized();
      if (i < cut.vertices.size()) {
        const auto it = edge_normal.find(edge_key(cut.vertices[i - 1], cut.vertices[i]));
        if (it != edge_normal.end()) mid = it->second;
      }
      // Vertex normal, edge normal at the middle, vertex normal: perpendicular to the surface
      // along the edge, and shared with every other cut at the vertices.
      const int n = 2 * std::max(1, static_cast<int>(std::ceil(0.5 * (b - a).norm() / kSubQuadMm)));
      for (int j = 1; j <= n; ++j) {
        const double f = static_cast<double>(j) / n;
        const Eigen::Vector3d d =
            f <= 0.5 ? (1 - 2 * f) * da + 2 * f * mid : (2 - 2 * f) * mid + (2 * f - 1) * db;
        rulings.push_back(j == n ? make_ruling(b, db, field)
                                 : make_ruling((1 - f) * a + f * b, d, field));
        rulings.back().vertex = j == n ? static_cast<std::int64_t>(i) : -1;
      }
    }
    rulings.front().vertex = 0;
    for (const Ruling& r : rulings)
      if (r.length >= options.max_ruling_walls * options.wall_mm) {
        stuck_cuts_.push_back(cut.id);
        break;
      }
    add_rise(rulings);
    for (std::size_t i = 1; i < rulings.size(); ++i) add_quad(rulings[i - 1], rulings[i]);
    cut_ids_.push_back(cut.id);
    rulings_.push_back(std::move(rulings));
  }
  for (std::uint32_t i = 0; i < triangles_.size(); ++i) {
    const auto& c = triangles_[i].corner;
    const Box3 box{c[0].cwiseMin(c[1]).cwiseMin(c[2]), c[0].cwiseMax(c[1]).cwiseMax(c[2])};
    grid_.insert(inflate(box, max_half_width_ + options.voxel_mm), i);
  }
  add_sectors(layout);
}

void CutSheets::add_piece_faces(const IndexedMesh& mesh_mm, const CutLayout& layout) {
  if (layout.cuts.empty() || layout.piece_of_face.size() != mesh_mm.triangles.size()) return;
  const double reach = options_.wall_mm + options_.voxel_mm + 2 * max_half_width_;
  for (std::uint32_t f = 0; f < mesh_mm.triangles.size(); ++f) {
    const Triangle& t = mesh_mm.triangles[f];
    const std::array<Eigen::Vector3d, 3> c{mesh_mm.positions[t[0]], mesh_mm.positions[t[1]],
                                           mesh_mm.positions[t[2]]};
    face_grid_.insert(
        inflate({c[0].cwiseMin(c[1]).cwiseMin(c[2]), c[0].cwiseMax(c[1]).cwiseMax(c[2])}, reach),
        f);
    faces_.push_back(c);
    face_piece_.push_back(layout.piece_of_face[f]);
  }
}

// Positive near the medial surface between two pieces that face each other across the wall.
double CutSheets::split_value(const Eigen::Vector3d& p, double phi) const {
  const bool any_height = phi < 0;  // piece_split_value
  if (faces_.empty() || phi == 0 || phi > options_.wall_mm + options_.voxel_mm) return -1e9;
  const std::vector<std::uint32_t>* near = face_grid_.near(p);
  if (!near) return -1e9;
  struct Nearest {
    double d2 = std::numeric_limits<double>::max();
    std::int32_t piece = -1;
    Eigen::Vector3d foot{0, 0, 0};
  };
  Nearest own;
  std::vector<std::pair<std::int32_t, std::pair<double, Eigen::Vector3d>>>
      per_piece;  // nearest of each piece
  for (std::uint32_t f : *near) {
    Eigen::Vector3d w;
    const Eigen::Vector3d c = closest_on_triangle(p, faces_[f][0], faces_[f][1], faces_[f][2], &w);
    const double d2 = (p - c).squaredNorm();
    auto it = std::find_if(per_piece.begin(), per_piece.end(),
                           [&](const auto& e) { return e.first == face_piece_[f]; });
    if (it == per_piece.end())
      per_piece.push_back({face_piece_[f], {d2, c}});
    else if (d2 < it->second.first)
      it->second = {d2, c};
    if (d2 < own.d2) own = {d2, face_piece_[f], c};
  }
  double best = -1e9;
  const double d_own = std::sqrt(own.d2), half = any_height ? max_half_width_ : half_width(phi);
  const Eigen::Vector3d to_own = own.foot - p;
  for (const auto& [piece, nearest] : per_piece) {
    if (piece == own.piece) continue;
    const double d_other = std::sqrt(nearest.first);
    const double value = half - 0.5 * (d_other - d_own);
    if (value <= best) continue;
    const Eigen::Vector3d to_other = nearest.second - p;
    if (to_own.dot(to_other) < kSplitCos * d_own * d_other) best = value;
  }
  return best;
}

// The two pieces nearest to `p` (of the faces registered around it), with their distances; -1
// for a piece when fewer are near.
std::array<std::pair<std::int32_t, double>, 2> CutSheets::nearest_pieces(
    const Eigen::Vector3d& p) const {
  std::array<std::pair<std::int32_t, double>, 2> out{
      {{-1, std::numeric_limits<double>::max()}, {-1, std::numeric_limits<double>::max()}}};
  const std::vector<std::uint32_t>* near = face_grid_.near(p);
  if (!near) return out;
  for (std::uint32_t f : *near) {
    Eigen::Vector3d w;
    const double d =
        (p - closest_on_triangle(p, faces_[f][0], faces_[f][1], faces_[f][2], &w)).norm();
    const std::int32_t piece = face_piece_[f];
    if (piece == out[0].first) {
      out[0].second = std::min(out[0].second, d);
    } else if (piece == out[1].first) {
      out[1].second = std::min(out[1].second, d);
    } else if (d < out[1].second) {
      out[1] = {piece, d};
    }
    if (out[1].second < out[0].second) std::swap(out[0], out[1]);
  }
  return out;
}

// Nearest distance from `p` to the faces of `piece` registered around it.
double CutSheets::piece_distance(const Eigen::Vector3d& p, std::int32_t piece) const {
  double best = std::numeric_limits<double>::max();
  if (const std::vector<std::uint32_t>* near = face_grid_.near(p))
    for (std::uint32_t f : *near) {
      if (face_piece_[f] != piece) continue;
      Eigen::Vector3d w;
      best = std::min(
          best, (p - closest_on_triangle(p, faces_[f][0], faces_[f][1], faces_[f][2], &w)).norm());
    }
  return best;
}

// Along the vertex normal until out of the wall (or back inside the object across a crevice), or
// until the wall of one of the two pieces the cut separates no longer reaches: the sheet keeps
// apart the TPU of the two, and where only one piece's wall is left (a ruling leaning over a
// trough of one piece), a sheet through it would cut a wedge of that piece loose between the
// sheet, the medial split and the outer surface.
CutSheets::Ruling CutSheets::make_ruling(const Eigen::Vector3d& q, const Eigen::Vector3d& normal,
                                         const DistanceField& field) const {
  const double t = options_.wall_mm, v = options_.voxel_mm;
  Ruling r{q, normal.normalized(), 0, 0, 0, 0, -1};
  const double step = 0.5 * v, cap = options_.max_ruling_walls * t;
  r.depth = inward_depth(q, r.d, field);
  const auto pieces = nearest_pieces(q);
  const bool two = pieces[1].first >= 0 && pieces[1].second <= t + v;  // both walls reach q
  for (double h = step; h < cap; h += step) {
    const Eigen::Vector3d x = q + h * r.d;
    const double phi = field.signed_distance_mm(x);
    const bool one_wall_left =
        two && h > 4 * step &&
        std::max(piece_distance(x, pieces[0].first), piece_distance(x, pieces[1].first)) > t + v;
    if (phi > t + v || (h > 4 * step && phi < -step) || one_wall_left) {
      r.length = h + v;
      return r;
    }
  }
  r.length = cap;
  return r;
}

// How far back along -d from the cut line the sheet must start: a voxel past the first point
// where the sampled distance is a voxel inside the object (two voxels where the surface is
// resolved), not past the middle of a part thinner than that, at most a wall thickness.
double CutSheets::inward_depth(const Eigen::Vector3d& q, const Eigen::Vector3d& d,
                               const DistanceField& field) const {
  const double v = options_.voxel_mm, step = 0.5 * v;
  double lowest = field.signed_distance_mm(q);
  for (double s = step; s < options_.wall_mm; s += step) {
    const double phi = field.signed_distance_mm(q - s * d);
    if (phi < -v) return std::max(2 * v, s + v);
    if (phi > lowest + v) return std::max(2 * v, s);  // through the middle of a thin part
    lowest = std::min(lowest, phi);
  }
  return options_.wall_mm;
}

// A ruling whose wall exit lies under a socket (within its radius plus a quad, so the quads to
// its neighbours cover the whole socket; not lower than the socket's foot, a wall under its
// base, by more than its radius) rises to the socket's top.
void CutSheets::add_rise(std::vector<Ruling>& rulings) const {
  const double reach = kSubQuadMm + options_.voxel_mm;
  for (std::size_t i = 0; i < rulings.size(); ++i) {
    const Eigen::Vector3d knee = rulings[i].q + rulings[i].length * rulings[i].d;
    for (const SheetSocket& s : sockets_) {
      const Eigen::Vector3d rel = knee - s.base_mm;
      const double vertical = rel.dot(up_), radial = (rel - vertical * up_).norm();
      const bool under = vertical < s.height_mm && vertical > -(options_.wall_mm + s.radius_mm);
      if (!under || radial >= s.radius_mm + reach + options_.voxel_mm) continue;
      rulings[i].rise = std::max(rulings[i].rise, s.height_mm - vertical + options_.voxel_mm);
      rulings[i].drop = std::max(rulings[i].drop, vertical + s.depth_mm + options_.voxel_mm);
    }
  }
}

// Two triangles between neighbouring rulings below the knee, two more above it.
void CutSheets::add_quad(const Ruling& s0, const Ruling& s1) {
  if ((s1.q - s0.q).norm() == 0) return;
  const Eigen::Vector3d a = s0.q - s0.depth * s0.d,
                        b = s0.q + s0.length * s0.d;  // from inside the object
  const Eigen::Vector3d c = s1.q - s1.depth * s1.d, d = s1.q + s1.length * s1.d;
  triangles_.push_back({{a, c, d}, {-s0.depth, -s1.depth, s1.length}});
  triangles_.push_back({{a, d, b}, {-s0.depth, s1.length, s0.length}});
  if (s0.rise <= 0 && s1.rise <= 0) return;
  const Eigen::Vector3d b2 = b + s0.rise * up_, d2 = d + s1.rise * up_;
  triangles_.push_back({{b, d, d2}, {s0.length, s1.length, s1.length + s1.rise}});
  triangles_.push_back({{b, d2, b2}, {s0.length, s1.length + s1.rise, s0.length + s0.rise}});
  const Eigen::Vector3d b3 = b - s0.drop * up_, d3 = d - s1.drop * up_;
  const double top = options_.wall_mm + options_.voxel_mm;  // full width below the knee too
  triangles_.push_back({{b, d3, d}, {top, top, top}, true});
  triangles_.push_back({{b, b3, d3}, {top, top, top}, true});
}

// At every polyline vertex, the directions of all cut segments leaving it, in angular order
// around its ruling; every pair of neighbours closer than kMaxFillAngle gets a sector fill.
void CutSheets::add_sectors(const CutLayout& layout) {
  struct Leg {
    Eigen::Vector3d dir;
    double length;
  };
  std::map<std::int64_t, std::pair<Ruling, std::vector<Leg>>> at_vertex;
  for (std::size_t k = 0; k < rulings_.size(); ++k) {
    const Cut& cut = layout.cuts[k];
    const std::vector<Ruling>& rs = rulings_[k];
    for (std::size_t i = 0; i < rs.size(); ++i) {
      if (rs[i].vertex < 0) continue;
      const auto v = static_cast<std::size_t>(rs[i].vertex);
      const std::int64_t key = v < cut.vertices.size() && cut.vertices[v] != kNoCutVertex
                                   ? cut.vertices[v]
                                   : -1 - static_cast<std::int64_t>(k * 1000000 + v);
      auto& entry = at_vertex.try_emplace(key, rs[i], std::vector<Leg>{}).first->second;
      for (std::size_t j : {v - 1, v + 1}) {
        if (j >= cut.points_mm.size()) continue;
        const double len = (cut.points_mm[j] - rs[i].q).norm();
        if (len > 0)
          entry.second.push_back(
              {(cut.points_mm[j] - rs[i].q) / len, straight_run(cut.points_mm, v, j)});
      }
    }
  }
  for (const auto& [key, entry] : at_vertex) {
    const Ruling& r = entry.first;
    std::vector<std::pair<double, Leg>> legs;
    const Eigen::Vector3d b1 = r.d.unitOrthogonal(), b2 = r.d.cross(b1);
    for (const Leg& leg : entry.second) {
      const Eigen::Vector3d e = leg.dir - leg.dir.dot(r.d) * r.d;
      if (e.norm() < 1e-9) continue;
      legs.push_back({std::atan2(e.dot(b2), e.dot(b1)), {e.normalized(), leg.length}});
    }
    if (legs.size() < 2) continue;
    std::sort(legs.begin(), legs.end(),
              [](const auto& x, const auto& y) { return x.first < y.first; });
    for (std::size_t i = 0; i < legs.size(); ++i) {
      const auto& [a0, l0] = legs[i];
      const auto& [a1, l1] = legs[(i + 1) % legs.size()];
      const double theta = std::fmod(a1 - a0 + 4 * std::numbers::pi, 2 * std::numbers::pi);
      if (theta >= kMaxFillAngle || theta < 1e-6) continue;
      Sector s{r.q,
               r.d,
               r.d.cross(l0.dir),
               r.d.cross(l1.dir),
               0.5 / std::sin(0.5 * theta),
               0.5 * std::min(l0.length, l1.length),
               r.length,
               r.depth};
      if (s.n1.dot(l1.dir) < 0) s.n1 = -s.n1;
      if (s.n2.dot(l0.dir) < 0) s.n2 = -s.n2;
      s.n1.normalize(), s.n2.normalize();
      const double radius =
          std::min(s.radius_cap, (2 * max_half_width_ + 2 * options_.voxel_mm) * s.inv_two_sin);
      const Eigen::Vector3d top = r.q + r.length * r.d, bottom = r.q - r.depth * r.d;
      sector_grid_.insert(
          inflate({bottom.cwiseMin(top), bottom.cwiseMax(top)}, radius + options_.voxel_mm),
          static_cast<std::uint32_t>(sectors_.size()));
      sectors_.push_back(s);
    }
  }
}

// Positive inside the wedge between the two sheets, out to where the solid between them is two
// voxels thick at that height.
double CutSheets::sector_value(const Sector& s, const Eigen::Vector3d& p) const {
  const Eigen::Vector3d rel = p - s.q;
  const double h = rel.dot(s.d);
  const Eigen::Vector3d w = rel - h * s.d;
  const double radius =
      std::min(s.radius_cap, (2 * half_width(h) + 2 * options_.voxel_mm) * s.inv_two_sin);
  return std::min({w.dot(s.n1), w.dot(s.n2), radius - w.norm(), h + s.depth, s.length - h});
}

double CutSheets::half_width(double height_mm) const {
  return 0.5 * options_.gap_mm +
         std::clamp(height_mm, 0.0, options_.wall_mm + options_.voxel_mm) * tan_half_;
}

double CutSheets::slot_value(const Eigen::Vector3d& p, double phi) const {
  double best = -1e9;
  if (const std::vector<std::uint32_t>* near = grid_.near(p))
    for (std::uint32_t id : *near) {
      const SheetTriangle& tri = triangles_[id];
      Eigen::Vector3d w;
      const Eigen::Vector3d c =
          closest_on_triangle(p, tri.corner[0], tri.corner[1], tri.corner[2], &w);
      const double value = half_width(w.dot(tri.height)) - (p - c).norm();
      best = std::max(best, tri.outside_wall ? std::min(value, phi - options_.wall_mm) : value);
    }
  if (const std::vector<std::uint32_t>* near = sector_grid_.near(p))
    for (std::uint32_t id : *near) best = std::max(best, sector_value(sectors_[id], p));
  return best > 0 ? best : std::max(best, split_value(p, phi));
}

std::vector<SheetProbe> CutSheets::probes() const {
  std::vector<SheetProbe> out;
  for (std::size_t k = 0; k < rulings_.size(); ++k) {
    double along = 0;
    for (std::size_t i = 0; i < rulings_[k].size(); ++i) {
      const Ruling& r = rulings_[k][i];
      if (i > 0) along += (r.q - rulings_[k][i - 1].q).norm();
      for (double depth : {0.05, 0.25, 0.5, 0.75})
        out.push_back({cut_ids_[k], along, depth, r.q + depth * r.length * r.d});
      if (r.rise > 0)
        out.push_back({cut_ids_[k], along, 1.5, r.q + r.length * r.d + 0.5 * r.rise * up_});
    }
  }
  return out;
}

}  // namespace flexcast
