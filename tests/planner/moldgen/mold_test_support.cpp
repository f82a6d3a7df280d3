#include "tests/planner/moldgen/mold_test_support.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <queue>
#include <unordered_map>

#include "planner/moldgen/mold_geometry.h"
#include "tests/planner/helpers/test_meshes.h"

namespace flexcast::testing {

std::vector<std::uint32_t> edge_path(const IndexedMesh& mesh, std::uint32_t from,
                                     std::uint32_t to) {
  const std::size_t n = mesh.positions.size();
  std::vector<std::vector<std::uint32_t>> adj(n);
  for (const Triangle& t : mesh.triangles)
    for (int k = 0; k < 3; ++k)
      adj[t[k]].push_back(t[(k + 1) % 3]), adj[t[(k + 1) % 3]].push_back(t[k]);
  std::vector<double> dist(n, std::numeric_limits<double>::infinity());
  std::vector<std::uint32_t> prev(n, from);
  using Item = std::pair<double, std::uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  dist[from] = 0;
  queue.push({0, from});
  while (!queue.empty()) {
    auto [d, v] = queue.top();
    queue.pop();
    if (d > dist[v]) continue;
    for (std::uint32_t u : adj[v]) {
      const double nd = d + (mesh.positions[u] - mesh.positions[v]).norm();
      if (nd < dist[u]) dist[u] = nd, prev[u] = v, queue.push({nd, u});
    }
  }
  std::vector<std::uint32_t> path{to};
  while (path.back() != from) path.push_back(prev[path.back()]);
  std::reverse(path.begin(), path.end());
  return path;
}

std::uint32_t extreme_vertex(const IndexedMesh& mesh, int axis, bool lowest) {
  std::uint32_t best = 0;
  for (std::uint32_t v = 1; v < mesh.positions.size(); ++v) {
    const double a = mesh.positions[v][axis], b = mesh.positions[best][axis];
    if (lowest ? a < b : a > b) best = v;
  }
  return best;
}

std::vector<std::vector<std::uint32_t>> three_meridian_paths(const IndexedMesh& sphere,
                                                             double radius_mm) {
  const std::uint32_t north = extreme_vertex(sphere, 2, false),
                      south = extreme_vertex(sphere, 2, true);
  std::vector<std::vector<std::uint32_t>> paths;
  for (int k = 0; k < 3; ++k) {
    const double longitude = 2 * M_PI * k / 3;
    const Eigen::Vector3d target(radius_mm * std::cos(longitude), radius_mm * std::sin(longitude),
                                 0);
    std::uint32_t equator = 0;
    for (std::uint32_t v = 0; v < sphere.positions.size(); ++v)
      if ((sphere.positions[v] - target).norm() < (sphere.positions[equator] - target).norm())
        equator = v;
    auto path = edge_path(sphere, north, equator);
    const auto rest = edge_path(sphere, equator, south);
    path.insert(path.end(), rest.begin() + 1, rest.end());
    paths.push_back(path);
  }
  return paths;
}

PoleFrame pole_frame(const IndexedMesh& sphere) {
  PoleFrame f;
  for (std::uint32_t v = 0; v < sphere.positions.size(); ++v)
    if ((sphere.positions[v] + sphere.positions[f.north]).norm() <
        (sphere.positions[f.south] + sphere.positions[f.north]).norm())
      f.south = v;
  f.axis = sphere.positions[f.north].normalized();
  f.b1 = f.axis.unitOrthogonal();
  f.b2 = f.axis.cross(f.b1);
  return f;
}

Cut smooth_meridian_cut(const IndexedMesh& sphere, const PoleFrame& poles, double radius_mm,
                        double longitude, double step_mm) {
  const Eigen::Vector3d e = std::cos(longitude) * poles.b1 + std::sin(longitude) * poles.b2;
  const int steps = static_cast<int>(std::ceil(M_PI * radius_mm / step_mm));
  Cut cut;
  for (int i = 0; i <= steps; ++i) {
    const Eigen::Vector3d target =
        radius_mm * (std::cos(M_PI * i / steps) * poles.axis + std::sin(M_PI * i / steps) * e);
    Eigen::Vector3d point = target;
    std::uint32_t face = 0;
    double best = std::numeric_limits<double>::infinity();
    for (std::uint32_t f = 0; f < sphere.triangles.size(); ++f) {
      const Triangle& t = sphere.triangles[f];
      Eigen::Vector3d w;
      const Eigen::Vector3d q = mold_detail::closest_on_triangle(
          target, sphere.positions[t[0]], sphere.positions[t[1]], sphere.positions[t[2]], &w);
      if ((q - target).squaredNorm() < best) best = (q - target).squaredNorm(), point = q, face = f;
    }
    const bool end = i == 0 || i == steps;
    cut.points_mm.push_back(end ? sphere.positions[i == 0 ? poles.north : poles.south] : point);
    cut.vertices.push_back(i == 0 ? poles.north : i == steps ? poles.south : kNoCutVertex);
    cut.faces.push_back(face);
    if (i > 0) cut.length_mm += (cut.points_mm[i] - cut.points_mm[i - 1]).norm();
  }
  return cut;
}

CutLayout make_layout(const IndexedMesh& mesh_mm,
                      const std::vector<std::vector<std::uint32_t>>& cut_paths) {
  CutLayout layout;
  layout.mesh_file = "in-code";
  layout.scale_to_mm = 1.0;
  layout.mesh = mesh_fingerprint(mesh_mm);
  for (const auto& path : cut_paths) {
    Cut cut;
    cut.id = static_cast<std::uint32_t>(layout.cuts.size());
    cut.patches = {0, 0};
    cut.vertices = path;
    for (std::uint32_t v : path) cut.points_mm.push_back(mesh_mm.positions[v]);
    for (std::size_t i = 1; i < cut.points_mm.size(); ++i)
      cut.length_mm += (cut.points_mm[i] - cut.points_mm[i - 1]).norm();
    layout.total_cut_length_mm += cut.length_mm;
    layout.cuts.push_back(cut);
  }
  layout.pieces = 1;
  layout.initial_patches = 1;
  layout.piece_of_face.assign(mesh_mm.triangles.size(), 0);
  return layout;
}

IndexedMesh make_sea_urchin(double arm_mm, double width_mm) {
  const IndexedMesh ico = make_icosphere(1.0, 0);
  std::vector<IndexedMesh> arms;
  for (const Eigen::Vector3d& dir : ico.positions) {
    IndexedMesh box = make_cube(1.0, Eigen::Vector3d(-0.5, -0.5, -0.5));
    const Eigen::Matrix3d r =
        Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitX(), dir).toRotationMatrix();
    for (Eigen::Vector3d& p : box.positions) {
      const Eigen::Vector3d local((p.x() + 0.5) * arm_mm, p.y() * width_mm, p.z() * width_mm);
      p = r * local;
    }
    arms.push_back(box);
  }
  return concatenate(arms);
}

double winding_number(const IndexedMesh& mesh, const Eigen::Vector3d& p) {
  double total = 0;
  for (const Triangle& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.positions[t[0]] - p, b = mesh.positions[t[1]] - p,
                          c = mesh.positions[t[2]] - p;
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    const double num = a.dot(b.cross(c));
    const double den = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
    total += 2 * std::atan2(num, den);
  }
  return total / (4 * M_PI);
}

std::vector<std::uint32_t> faces_near_segment(const IndexedMesh& mesh, const Eigen::Vector3d& a,
                                              const Eigen::Vector3d& b, double margin_mm) {
  const Eigen::Vector3d lo = a.cwiseMin(b).array() - margin_mm,
                        hi = a.cwiseMax(b).array() + margin_mm;
  std::vector<std::uint32_t> out;
  for (std::uint32_t f = 0; f < mesh.triangles.size(); ++f) {
    const Triangle& t = mesh.triangles[f];
    const Eigen::Vector3d fmin =
        mesh.positions[t[0]].cwiseMin(mesh.positions[t[1]]).cwiseMin(mesh.positions[t[2]]);
    const Eigen::Vector3d fmax =
        mesh.positions[t[0]].cwiseMax(mesh.positions[t[1]]).cwiseMax(mesh.positions[t[2]]);
    if ((fmin.array() <= hi.array()).all() && (lo.array() <= fmax.array()).all()) out.push_back(f);
  }
  return out;
}

bool inside_by_ray(const IndexedMesh& mesh, const std::vector<std::uint32_t>& faces,
                   const Eigen::Vector3d& p, const Eigen::Vector3d& dir) {
  int crossings = 0;
  for (std::uint32_t f : faces) {
    const Triangle& t = mesh.triangles[f];
    const Eigen::Vector3d e1 = mesh.positions[t[1]] - mesh.positions[t[0]];
    const Eigen::Vector3d e2 = mesh.positions[t[2]] - mesh.positions[t[0]];
    const Eigen::Vector3d h = dir.cross(e2);
    const double det = e1.dot(h);
    if (std::abs(det) < 1e-14) continue;
    const Eigen::Vector3d s = p - mesh.positions[t[0]];
    const double u = s.dot(h) / det;
    if (u < 0 || u > 1) continue;
    const Eigen::Vector3d qv = s.cross(e1);
    const double v = dir.dot(qv) / det;
    if (v < 0 || u + v > 1) continue;
    if (e2.dot(qv) / det > 0) ++crossings;
  }
  return crossings % 2 == 1;
}

std::vector<std::uint32_t> face_components(const IndexedMesh& mesh, std::size_t* count) {
  std::vector<std::uint32_t> parent(mesh.positions.size());
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (const Triangle& t : mesh.triangles) {
    parent[find(t[1])] = find(t[0]);
    parent[find(t[2])] = find(t[0]);
  }
  std::vector<std::int64_t> label(mesh.positions.size(), -1);
  std::vector<std::uint32_t> out;
  std::size_t next = 0;
  for (const Triangle& t : mesh.triangles) {
    const std::uint32_t root = find(t[0]);
    if (label[root] < 0) label[root] = static_cast<std::int64_t>(next++);
    out.push_back(static_cast<std::uint32_t>(label[root]));
  }
  if (count) *count = next;
  return out;
}

}  // namespace flexcast::testing

namespace flexcast::testing {
namespace {

std::uint64_t undirected(std::uint32_t a, std::uint32_t b) {
  return (static_cast<std::uint64_t>(std::min(a, b)) << 32) | std::max(a, b);
}

// Closest point on a triangle by projecting onto the plane and, when outside, onto the edges.
Eigen::Vector3d nearest_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                    const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d n = (b - a).cross(c - a);
  const double n2 = n.squaredNorm();
  if (n2 > 0) {
    const Eigen::Vector3d x = p - n * ((p - a).dot(n) / n2);
    const double u = (b - x).cross(c - x).dot(n), v = (c - x).cross(a - x).dot(n),
                 w = (a - x).cross(b - x).dot(n);
    if (u >= 0 && v >= 0 && w >= 0) return x;
  }
  Eigen::Vector3d best = a;
  for (const auto& [s, e] : {std::pair{a, b}, std::pair{b, c}, std::pair{c, a}}) {
    const Eigen::Vector3d d = e - s;
    const double len2 = d.squaredNorm();
    const Eigen::Vector3d x =
        s + (len2 > 0 ? std::clamp((p - s).dot(d) / len2, 0.0, 1.0) : 0.0) * d;
    if ((x - p).squaredNorm() < (best - p).squaredNorm()) best = x;
  }
  return best;
}

// Mold faces bucketed in 1 mm cells, only those near the cuts.
class MoldFaces {
 public:
  MoldFaces(const IndexedMesh& mold, const std::vector<Eigen::Vector3d>& near_points,
            double reach_mm)
      : mold_(mold) {
    std::unordered_map<std::int64_t, char> wanted;
    for (const Eigen::Vector3d& p : near_points) {
      const Eigen::Vector3i c = cell(p);
      const int r = static_cast<int>(std::ceil(reach_mm)) + 1;
      for (int x = -r; x <= r; ++x)
        for (int y = -r; y <= r; ++y)
          for (int z = -r; z <= r; ++z) wanted[key(c + Eigen::Vector3i(x, y, z))] = 1;
    }
    for (std::uint32_t f = 0; f < mold.triangles.size(); ++f) {
      const Triangle& t = mold.triangles[f];
      const Eigen::Vector3d lo =
          mold.positions[t[0]].cwiseMin(mold.positions[t[1]]).cwiseMin(mold.positions[t[2]]);
      const Eigen::Vector3d hi =
          mold.positions[t[0]].cwiseMax(mold.positions[t[1]]).cwiseMax(mold.positions[t[2]]);
      const Eigen::Vector3i a = cell(lo), b = cell(hi);
      for (int x = a.x(); x <= b.x(); ++x)
        for (int y = a.y(); y <= b.y(); ++y)
          for (int z = a.z(); z <= b.z(); ++z)
            if (wanted.count(key({x, y, z}))) cells_[key({x, y, z})].push_back(f);
    }
  }
  // True when p is inside the solid: behind the plane of the nearest face (of the faces about as
  // near, the one seen most squarely decides, which settles points nearest an edge or corner).
  bool inside(const Eigen::Vector3d& p) const {
    double best = 1e18, best_dot = 0;
    const Eigen::Vector3i c = cell(p);
    for (int x = -2; x <= 2; ++x)
      for (int y = -2; y <= 2; ++y)
        for (int z = -2; z <= 2; ++z) {
          const auto it = cells_.find(key(c + Eigen::Vector3i(x, y, z)));
          if (it == cells_.end()) continue;
          for (std::uint32_t f : it->second) {
            const Triangle& t = mold_.triangles[f];
            const Eigen::Vector3d &a = mold_.positions[t[0]], &b = mold_.positions[t[1]],
                                  &cc = mold_.positions[t[2]];
            const Eigen::Vector3d q = nearest_on_triangle(p, a, b, cc);
            const double d = (p - q).norm();
            const Eigen::Vector3d n = (b - a).cross(cc - a).normalized();
            const double dot = d > 0 ? (p - q).dot(n) / d : 0;
            if (d < best - 1e-9 || (d < best + 1e-9 && std::abs(dot) > std::abs(best_dot)))
              best = d, best_dot = dot;
          }
        }
    return best_dot < 0;
  }

 private:
  static Eigen::Vector3i cell(const Eigen::Vector3d& p) {
    return {static_cast<int>(std::floor(p.x())), static_cast<int>(std::floor(p.y())),
            static_cast<int>(std::floor(p.z()))};
  }
  static std::int64_t key(const Eigen::Vector3i& c) {
    constexpr std::int64_t o = 1 << 20;
    return ((c.x() + o) << 42) | ((c.y() + o) << 21) | (c.z() + o);
  }
  const IndexedMesh& mold_;
  std::unordered_map<std::int64_t, std::vector<std::uint32_t>> cells_;
};

// A point along a cut where the probe looks through the wall, at a quarter, half and three
// quarters of it.
struct Station {
  std::uint32_t cut;
  Eigen::Vector3d q;                      // on the cut, mesh frame
  double length;                          // of cut it stands for, mm
  std::array<Eigen::Vector3d, 3> probes;  // casting frame
};

// Normal of every mesh edge: the mean of its faces' normals.
std::unordered_map<std::uint64_t, Eigen::Vector3d> edge_normals(const IndexedMesh& mesh_mm) {
  std::unordered_map<std::uint64_t, Eigen::Vector3d> edge_normal;
  for (const Triangle& t : mesh_mm.triangles) {
    const Eigen::Vector3d n = (mesh_mm.positions[t[1]] - mesh_mm.positions[t[0]])
                                  .cross(mesh_mm.positions[t[2]] - mesh_mm.positions[t[0]])
                                  .normalized();
    for (int k = 0; k < 3; ++k) {
      auto [it, added] = edge_normal.emplace(undirected(t[k], t[(k + 1) % 3]), n);
      if (!added) it->second = (it->second + n).normalized();
    }
  }
  return edge_normal;
}

// Stations every 0.5 mm along every cut of `layout`.
std::vector<Station> cut_stations(const Eigen::Matrix3d& rotation, const IndexedMesh& mesh_mm,
                                  const CutLayout& layout, double wall_mm) {
  const std::unordered_map<std::uint64_t, Eigen::Vector3d> edge_normal = edge_normals(mesh_mm);
  const auto face_normal = [&](std::uint32_t f) {
    const Triangle& t = mesh_mm.triangles.at(f);
    return Eigen::Vector3d((mesh_mm.positions[t[1]] - mesh_mm.positions[t[0]])
                               .cross(mesh_mm.positions[t[2]] - mesh_mm.positions[t[0]])
                               .normalized());
  };
  std::vector<Station> stations;
  for (const Cut& cut : layout.cuts)
    for (std::size_t i = 1; i < std::max(cut.vertices.size(), cut.points_mm.size()); ++i) {
      // Along mesh edges: the edge's normal; a smooth curve's segment (a point inside a face,
      // kNoCutVertex): the mean normal of the faces under its two ends.
      const bool on_edge = i < cut.vertices.size() && cut.vertices[i - 1] != kNoCutVertex &&
                           cut.vertices[i] != kNoCutVertex;
      const Eigen::Vector3d a = on_edge ? mesh_mm.positions[cut.vertices[i - 1]]
                                        : cut.points_mm[i - 1],
                            b = on_edge ? mesh_mm.positions[cut.vertices[i]] : cut.points_mm[i];
      const Eigen::Vector3d n =
          on_edge
              ? edge_normal.at(undirected(cut.vertices[i - 1], cut.vertices[i]))
              : Eigen::Vector3d(
                    (face_normal(cut.faces.at(i - 1)) + face_normal(cut.faces.at(i))).normalized());
      const int steps = std::max(1, static_cast<int>(std::ceil((b - a).norm() / 0.5)));
      for (int j = 0; j < steps; ++j) {
        const Eigen::Vector3d q = a + ((j + 0.5) / steps) * (b - a);
        Station s{cut.id, q, (b - a).norm() / steps, {}};
        for (int k = 0; k < 3; ++k) s.probes[k] = rotation * (q + (0.25 * (k + 1)) * wall_mm * n);
        stations.push_back(s);
      }
    }
  return stations;
}

// Distance from a point to the object's surface (mesh frame), within `reach_mm`.
class MeshDistance {
 public:
  MeshDistance(const IndexedMesh& mesh_mm, double reach_mm) : mesh_(mesh_mm), faces_(2.0) {
    for (std::uint32_t f = 0; f < mesh_mm.triangles.size(); ++f) {
      const Triangle& t = mesh_mm.triangles[f];
      const Eigen::Vector3d &a = mesh_mm.positions[t[0]], &b = mesh_mm.positions[t[1]],
                            &c = mesh_mm.positions[t[2]];
      faces_.insert(
          mold_detail::inflate({a.cwiseMin(b).cwiseMin(c), a.cwiseMax(b).cwiseMax(c)}, reach_mm),
          f);
    }
  }
  double operator()(const Eigen::Vector3d& p) const {
    double best = std::numeric_limits<double>::max();
    if (const std::vector<std::uint32_t>* ids = faces_.near(p))
      for (std::uint32_t f : *ids) {
        const Triangle& t = mesh_.triangles[f];
        Eigen::Vector3d w;
        best = std::min(best, (p - mold_detail::closest_on_triangle(p, mesh_.positions[t[0]],
                                                                    mesh_.positions[t[1]],
                                                                    mesh_.positions[t[2]], &w))
                                  .norm());
      }
    return best;
  }

 private:
  const IndexedMesh& mesh_;
  mold_detail::PrimitiveGrid faces_;
};

}  // namespace

CutProbe probe_cuts(const IndexedMesh& mold_mm, const Eigen::Matrix3d& rotation,
                    const IndexedMesh& mesh_mm, const CutLayout& layout, double wall_mm) {
  const std::vector<Station> stations = cut_stations(rotation, mesh_mm, layout, wall_mm);
  std::vector<Eigen::Vector3d> near;
  for (const Station& s : stations) near.push_back(rotation * s.q);
  const MoldFaces faces(mold_mm, near, wall_mm + 2);
  // At a concave corner a point `depth` out along the edge normal can be much closer to another
  // face of the object: it is not in the slot's wall there but in the solid beside the corner.
  // Points closer to the mesh than half their depth are skipped.
  const MeshDistance mesh_distance(mesh_mm, wall_mm);
  const Eigen::Matrix3d to_mesh = rotation.transpose();
  CutProbe out;
  for (const Station& s : stations) {
    ++out.stations;
    out.length_mm += s.length;
    int closed_at = 0;
    for (int k = 2; k >= 0; --k) {
      const double depth = 0.25 * (k + 1) * wall_mm;
      if (mesh_distance(to_mesh * s.probes[k]) < 0.5 * depth) continue;
      if (faces.inside(s.probes[k])) closed_at = k + 1;
    }
    if (closed_at == 0) {
      out.open_mm += s.length;
      continue;
    }
    if (out.closed_stations++ == 0) {
      out.first_closed_cut = s.cut;
      out.first_closed_mm = s.q;
    }
    out.closed_mm.push_back(s.q);
    out.closed_depth.push_back(closed_at);
    out.closed_cut.push_back(s.cut);
  }
  return out;
}

bool open_through_wall(const IndexedMesh& mold_mm, const Eigen::Matrix3d& rotation,
                       const Eigen::Vector3d& point_mm, const Eigen::Vector3d& normal,
                       double wall_mm) {
  const MoldFaces faces(mold_mm, {rotation * point_mm}, wall_mm + 2);
  for (int k = 1; k <= 3; ++k)
    if (faces.inside(rotation * (point_mm + 0.25 * k * wall_mm * normal.normalized())))
      return false;
  return true;
}

double sampled_distance_mm(const IndexedMesh& from, const IndexedMesh& to, std::size_t samples,
                           double reach_mm) {
  const double cell = std::max(4 * reach_mm, 0.25);
  std::unordered_map<std::int64_t, std::vector<std::uint32_t>> cells;
  const auto key = [&](const Eigen::Vector3i& c) {
    constexpr std::int64_t o = 1 << 20;
    return ((c.x() + o) << 42) | ((c.y() + o) << 21) | (c.z() + o);
  };
  const auto cell_of = [&](const Eigen::Vector3d& p) {
    return Eigen::Vector3i(static_cast<int>(std::floor(p.x() / cell)),
                           static_cast<int>(std::floor(p.y() / cell)),
                           static_cast<int>(std::floor(p.z() / cell)));
  };
  for (std::uint32_t f = 0; f < to.triangles.size(); ++f) {
    const Triangle& t = to.triangles[f];
    const Eigen::Vector3i a = cell_of(
        to.positions[t[0]].cwiseMin(to.positions[t[1]]).cwiseMin(to.positions[t[2]]).array() -
        reach_mm);
    const Eigen::Vector3i b = cell_of(
        to.positions[t[0]].cwiseMax(to.positions[t[1]]).cwiseMax(to.positions[t[2]]).array() +
        reach_mm);
    for (int x = a.x(); x <= b.x(); ++x)
      for (int y = a.y(); y <= b.y(); ++y)
        for (int z = a.z(); z <= b.z(); ++z) cells[key({x, y, z})].push_back(f);
  }
  const auto distance = [&](const Eigen::Vector3d& p) {
    const auto it = cells.find(key(cell_of(p)));
    double best = reach_mm;
    if (it == cells.end()) return best;
    for (std::uint32_t f : it->second) {
      const Triangle& t = to.triangles[f];
      best = std::min(best, (p - nearest_on_triangle(p, to.positions[t[0]], to.positions[t[1]],
                                                     to.positions[t[2]]))
                                .norm());
    }
    return best;
  };
  std::vector<double> area_sum;
  double total = 0;
  for (const Triangle& t : from.triangles) {
    total += 0.5 * (from.positions[t[1]] - from.positions[t[0]])
                       .cross(from.positions[t[2]] - from.positions[t[0]])
                       .norm();
    area_sum.push_back(total);
  }
  double worst = 0;
  for (std::size_t f = 0; f < from.triangles.size(); ++f) {
    const Triangle& t = from.triangles[f];
    worst = std::max(
        worst, distance((from.positions[t[0]] + from.positions[t[1]] + from.positions[t[2]]) / 3));
    for (int k = 0; k < 3; ++k) worst = std::max(worst, distance(from.positions[t[k]]));
  }
  std::uint64_t state = 0x9E3779B97F4A7C15ull;
  const auto uniform = [&] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(state >> 11) / 9007199254740992.0;
  };
  for (std::size_t i = 0; i < samples && total > 0; ++i) {
    const auto f = static_cast<std::size_t>(
        std::lower_bound(area_sum.begin(), area_sum.end(), uniform() * total) - area_sum.begin());
    const Triangle& t = from.triangles[std::min(f, from.triangles.size() - 1)];
    double u = uniform(), v = uniform();
    if (u + v > 1) u = 1 - u, v = 1 - v;
    worst = std::max(
        worst, distance(from.positions[t[0]] + u * (from.positions[t[1]] - from.positions[t[0]]) +
                        v * (from.positions[t[2]] - from.positions[t[0]])));
  }
  return worst;
}

IndexedMesh make_grid_box(const Eigen::Vector3d& size_mm, const Eigen::Vector3i& cells) {
  IndexedMesh mesh;
  std::map<std::array<int, 3>, std::uint32_t> index;
  const Eigen::Vector3d cell_mm = size_mm.cwiseQuotient(cells.cast<double>());
  auto vertex = [&](std::array<int, 3> c) {
    const auto [it, added] = index.emplace(c, static_cast<std::uint32_t>(mesh.positions.size()));
    if (added) mesh.positions.push_back(cell_mm.cwiseProduct(Eigen::Vector3d(c[0], c[1], c[2])));
    return it->second;
  };
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side <= 1; ++side) {
      const int u = (axis + 1) % 3, w = (axis + 2) % 3;
      for (int i = 0; i < cells[u]; ++i)
        for (int j = 0; j < cells[w]; ++j) {
          auto at = [&](int a, int b) {
            std::array<int, 3> c{};
            c[axis] = side * cells[axis], c[u] = a, c[w] = b;
            return vertex(c);
          };
          const std::uint32_t v00 = at(i, j), v10 = at(i + 1, j), v01 = at(i, j + 1),
                              v11 = at(i + 1, j + 1);
          if (side == 1) {
            mesh.triangles.push_back({v00, v10, v11});
            mesh.triangles.push_back({v00, v11, v01});
          } else {
            mesh.triangles.push_back({v00, v11, v10});
            mesh.triangles.push_back({v00, v01, v11});
          }
        }
    }
  return mesh;
}

IndexedMesh make_grid_cube(double size_mm, int n) {
  return make_grid_box(Eigen::Vector3d::Constant(size_mm), Eigen::Vector3i::Constant(n));
}

IndexedMesh make_uv_sphere(double radius_mm, int rings, int segments) {
  IndexedMesh mesh;
  mesh.positions.push_back({0, 0, radius_mm});
  for (int r = 1; r < rings; ++r)
    for (int s = 0; s < segments; ++s) {
      const double theta = M_PI * r / rings, phi = 2 * M_PI * s / segments;
      mesh.positions.push_back(radius_mm * Eigen::Vector3d(std::sin(theta) * std::cos(phi),
                                                           std::sin(theta) * std::sin(phi),
                                                           std::cos(theta)));
    }
  const auto south = static_cast<std::uint32_t>(mesh.positions.size());
  mesh.positions.push_back({0, 0, -radius_mm});
  auto at = [&](int r, int s) {
    return static_cast<std::uint32_t>(1 + (r - 1) * segments + (s % segments));
  };
  for (int s = 0; s < segments; ++s) {
    mesh.triangles.push_back({0, at(1, s), at(1, s + 1)});
    mesh.triangles.push_back({south, at(rings - 1, s + 1), at(rings - 1, s)});
    for (int r = 1; r + 1 < rings; ++r) {
      mesh.triangles.push_back({at(r, s), at(r + 1, s), at(r + 1, s + 1)});
      mesh.triangles.push_back({at(r, s), at(r + 1, s + 1), at(r, s + 1)});
    }
  }
  return mesh;
}

CutLayout make_layout_with_pieces(const IndexedMesh& mesh_mm,
                                  const std::vector<std::vector<std::uint32_t>>& cut_paths) {
  CutLayout layout = make_layout(mesh_mm, cut_paths);
  std::unordered_map<std::uint64_t, char> cut_edge;
  for (const auto& path : cut_paths)
    for (std::size_t i = 1; i < path.size(); ++i) cut_edge[undirected(path[i - 1], path[i])] = 1;
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> faces_of_edge;
  for (std::uint32_t f = 0; f < mesh_mm.triangles.size(); ++f)
    for (int k = 0; k < 3; ++k)
      faces_of_edge[undirected(mesh_mm.triangles[f][k], mesh_mm.triangles[f][(k + 1) % 3])]
          .push_back(f);
  std::vector<std::int32_t> piece(mesh_mm.triangles.size(), -1);
  std::int32_t pieces = 0;
  for (std::uint32_t seed = 0; seed < piece.size(); ++seed) {
    if (piece[seed] >= 0) continue;
    std::vector<std::uint32_t> stack{seed};
    piece[seed] = pieces;
    while (!stack.empty()) {
      const std::uint32_t f = stack.back();
      stack.pop_back();
      for (int k = 0; k < 3; ++k) {
        const std::uint64_t e =
            undirected(mesh_mm.triangles[f][k], mesh_mm.triangles[f][(k + 1) % 3]);
        if (cut_edge.count(e)) continue;
        for (std::uint32_t g : faces_of_edge[e])
          if (piece[g] < 0) piece[g] = pieces, stack.push_back(g);
      }
    }
    ++pieces;
  }
  layout.piece_of_face = piece;
  layout.pieces = static_cast<std::size_t>(pieces);
  return layout;
}

const EquatorCutSphere& equator_cut_sphere() {
  static const EquatorCutSphere sphere = [] {
    EquatorCutSphere c;
    c.mesh = make_uv_sphere(10, 24, 48);
    std::vector<std::uint32_t> equator;
    for (int s = 0; s <= 48; ++s)
      equator.push_back(static_cast<std::uint32_t>(1 + 11 * 48 + s % 48));
    c.layout = make_layout_with_pieces(c.mesh, {equator});
    c.options.vents.directions = 200;
    c.options.vents.forced_up = Eigen::Vector3d(1, 0, 0);
    c.options.mesh_tolerance_mm = 0;
    c.options.mesh_error_mm = 0;
    c.full = run_moldgen(c.mesh, c.layout, c.options);
    return c;
  }();
  return sphere;
}

RemoldedSphere remold_equator_cut_sphere(const MoldOptions& options) {
  const EquatorCutSphere& sphere = equator_cut_sphere();
  return {sphere, options, run_moldgen(sphere.mesh, sphere.layout, options)};
}

std::vector<Eigen::Vector3d> equator_cut_stations() {
  std::vector<Eigen::Vector3d> stations;
  for (int s = 0; s < 48; s += 5) {
    const double a = 2 * M_PI * (s + 0.5) / 48;
    stations.emplace_back(10 * std::cos(a) * std::cos(M_PI / 48),
                          10 * std::sin(a) * std::cos(M_PI / 48), 0);
  }
  return stations;
}

double equator_open_width_mm(const MoldResult& mold, const Eigen::Vector3d& q, double depth_mm) {
  const Eigen::Vector3d out = q.normalized(), side(0, 0, 1);
  const Eigen::Vector3d lo = mold.rotation * (q - 3 * side),
                        hi = mold.rotation * (q + 3 * side + out);
  const std::vector<std::uint32_t> faces =
      faces_near_segment(mold.mold_mm, lo.cwiseMin(hi), lo.cwiseMax(hi), 0.5);
  const Eigen::Vector3d ray = mold.rotation * (out + 0.013 * side).normalized();
  double width_mm = 0;
  for (double sign : {1.0, -1.0})
    for (double x = 0; x < 2; x += 0.005) {
      const Eigen::Vector3d p = mold.rotation * (q + depth_mm * out + sign * x * side);
      if (inside_by_ray(mold.mold_mm, faces, p, ray)) break;
      width_mm += 0.005;
    }
  return width_mm;
}

}  // namespace flexcast::testing
