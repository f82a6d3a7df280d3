#include "mold/mold_generator.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <array>
#include <limits>
#include <numbers>
#include <unordered_map>

#include "errors.h"
#include "mold/distance_field.h"

namespace flexcast {
namespace {

constexpr double kPi = std::numbers::pi;

// Uniform hash grid of primitive ids by bounding box, to find the few primitives near a voxel.
class PrimitiveGrid {
 public:
  explicit PrimitiveGrid(double cell_mm) : cell_(cell_mm) {}
  void insert(const Box3& box, std::uint32_t id) {
    const Eigen::Vector3i lo = cell_of(box.min), hi = cell_of(box.max);
    for (int x = lo.x(); x <= hi.x(); ++x)
      for (int y = lo.y(); y <= hi.y(); ++y)
        for (int z = lo.z(); z <= hi.z(); ++z) cells_[key(x, y, z)].push_back(id);
  }
  const std::vector<std::uint32_t>* near(const Eigen::Vector3d& p) const {
    const Eigen::Vector3i c = cell_of(p);
    const auto it = cells_.find(key(c.x(), c.y(), c.z()));
    return it == cells_.end() ? nullptr : &it->second;
  }

 private:
  Eigen::Vector3i cell_of(const Eigen::Vector3d& p) const {
    return {static_cast<int>(std::floor(p.x() / cell_)), static_cast<int>(std::floor(p.y() / cell_)),
            static_cast<int>(std::floor(p.z() / cell_))};
  }
  static std::int64_t key(int x, int y, int z) {
    constexpr std::int64_t o = 1 << 20;
    return ((x + o) << 42) | ((y + o) << 21) | (z + o);
  }
  double cell_;
  std::unordered_map<std::int64_t, std::vector<std::uint32_t>> cells_;
};

Box3 inflate(Box3 b, double r) {
  b.min.array() -= r;
  b.max.array() += r;
  return b;
}

Box3 segment_box(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r) {
  return inflate({a.cwiseMin(b), a.cwiseMax(b)}, r);
}

double segment_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).norm();
}

// Solid cylinder along unit `axis` through `base`, radius r, heights [z0, z1] along the axis.
struct Cylinder {
  Eigen::Vector3d base, axis;
  double radius = 0, z0 = 0, z1 = 0;
  double sdf(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d q = p - base;
    const double z = q.dot(axis);
    const double radial = (q - z * axis).norm() - radius;
    const double axial = std::max(z0 - z, z - z1);
    const double out = std::hypot(std::max(radial, 0.0), std::max(axial, 0.0));
    return out + std::min(std::max(radial, axial), 0.0);
  }
  Box3 box() const {
    const Eigen::Vector3d a = base + z0 * axis, b = base + z1 * axis;
    return segment_box(a, b, radius);
  }
};

// Peg: capsule shaft from a to b with a ball head at b.
struct Peg {
  Eigen::Vector3d a, b;
  double radius = 0, head_radius = 0;
  double sdf(const Eigen::Vector3d& p) const {
    return std::min(segment_distance(p, a, b) - radius, (p - b).norm() - head_radius);
  }
  Box3 box() const { return segment_box(a, b, std::max(radius, head_radius)); }
};

struct Socket {
  Cylinder solid, hole, seat;
};

// Removes connected components enclosing less than `min_mm3` (slivers the contour can leave
// where a cut slot crosses a socket); real mold pieces are far larger.
IndexedMesh drop_fragments(const IndexedMesh& mesh, double min_mm3, std::size_t* dropped,
                           std::vector<double>* kept_ml) {
  std::vector<std::uint32_t> parent(mesh.positions.size());
  for (std::uint32_t i = 0; i < parent.size(); ++i) parent[i] = i;
  auto find = [&](std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (const Triangle& t : mesh.triangles) {
    parent[find(t[1])] = find(t[0]);
    parent[find(t[2])] = find(t[0]);
  }
  std::unordered_map<std::uint32_t, double> six_volume;
  for (const Triangle& t : mesh.triangles)
    six_volume[find(t[0])] += mesh.positions[t[0]].dot(mesh.positions[t[1]].cross(mesh.positions[t[2]]));
  *dropped = 0;
  for (const auto& [root, v6] : six_volume) {
    if (std::abs(v6) / 6.0 < min_mm3) ++*dropped;
    else kept_ml->push_back(v6 / 6000.0);
  }
  std::sort(kept_ml->rbegin(), kept_ml->rend());
  if (*dropped == 0) return mesh;
  IndexedMesh out;
  std::vector<std::int64_t> remap(mesh.positions.size(), -1);
  for (const Triangle& t : mesh.triangles) {
    if (std::abs(six_volume[find(t[0])]) / 6.0 < min_mm3) continue;
    Triangle n;
    for (int k = 0; k < 3; ++k) {
      if (remap[t[k]] < 0) {
        remap[t[k]] = static_cast<std::int64_t>(out.positions.size());
        out.positions.push_back(mesh.positions[t[k]]);
      }
      n[k] = static_cast<std::uint32_t>(remap[t[k]]);
    }
    out.triangles.push_back(n);
  }
  return out;
}

// Merges vertices that are the same point once written in single precision (as every STL reader
// will weld them), then removes faces that became degenerate and pairs of coincident opposite
// faces (zero-thickness sheets). Returns how many faces were removed.
std::size_t weld_single_precision(IndexedMesh& mesh) {
  struct Key {
    float x, y, z;
    bool operator==(const Key&) const = default;
  };
  struct Hash {
    std::size_t operator()(const Key& k) const {
      std::uint32_t a, b, c;
      std::memcpy(&a, &k.x, 4), std::memcpy(&b, &k.y, 4), std::memcpy(&c, &k.z, 4);
      return (static_cast<std::size_t>(a) * 73856093u) ^ (static_cast<std::size_t>(b) * 19349663u) ^
             (static_cast<std::size_t>(c) * 83492791u);
    }
  };
  std::unordered_map<Key, std::uint32_t, Hash> index;
  std::vector<std::uint32_t> remap(mesh.positions.size());
  std::vector<Eigen::Vector3d> positions;
  for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
    const Key k{static_cast<float>(mesh.positions[v].x()), static_cast<float>(mesh.positions[v].y()),
                static_cast<float>(mesh.positions[v].z())};
    const auto [it, added] = index.emplace(k, static_cast<std::uint32_t>(positions.size()));
    if (added) positions.push_back(mesh.positions[v]);
    remap[v] = it->second;
  }
  std::unordered_map<std::uint64_t, std::size_t> by_corners;  // sorted corner triple -> face
  std::vector<Triangle> faces;
  std::vector<char> keep;
  for (const Triangle& t : mesh.triangles) {
    const Triangle n{remap[t[0]], remap[t[1]], remap[t[2]]};
    if (n[0] == n[1] || n[1] == n[2] || n[0] == n[2]) continue;
    std::array<std::uint32_t, 3> sorted{n[0], n[1], n[2]};
    std::sort(sorted.begin(), sorted.end());
    const std::uint64_t key = (static_cast<std::uint64_t>(sorted[0]) * 0x9E3779B97F4A7C15ull) ^
                              (static_cast<std::uint64_t>(sorted[1]) << 21) ^ static_cast<std::uint64_t>(sorted[2]);
    const auto it = by_corners.find(key);
    if (it != by_corners.end() && keep[it->second]) {
      keep[it->second] = 0;  // a coincident pair: a sheet of no thickness, remove both
      continue;
    }
    by_corners.emplace(key, faces.size());
    faces.push_back(n);
    keep.push_back(1);
  }
  const std::size_t before = mesh.triangles.size();
  mesh.positions = std::move(positions);
  mesh.triangles.clear();
  for (std::size_t f = 0; f < faces.size(); ++f)
    if (keep[f]) mesh.triangles.push_back(faces[f]);
  return before - mesh.triangles.size();
}

void validate(const MoldOptions& o) {
  auto positive = [](double v, const char* name) {
    if (!(v > 0) || !std::isfinite(v))
      throw UsageError(std::string(name) + " must be a positive number of millimetres, got " + std::to_string(v));
  };
  positive(o.shell_thickness_mm, "--thickness-mm");
  positive(o.cut_gap_mm, "--gap-mm");
  if (o.voxel_mm < 0) throw UsageError("--voxel-mm must be positive (or 0 to choose), got " + std::to_string(o.voxel_mm));
  if (!(o.cut_angle_deg >= 0 && o.cut_angle_deg < 120))
    throw UsageError("--cut-angle-deg must be in [0, 120), got " + std::to_string(o.cut_angle_deg));
  positive(o.peg_spacing_mm, "--peg-spacing-mm");
  positive(o.pour_hole_diameter_mm, "pour hole diameter");
  positive(o.vent_hole_diameter_mm, "vent hole diameter");
  if (o.funnel_socket_diameter_mm < o.pour_hole_diameter_mm || o.straw_socket_diameter_mm < o.vent_hole_diameter_mm)
    throw UsageError("a socket must be at least as wide as the hole under it");
}

}  // namespace

MoldResult run_moldgen(const IndexedMesh& mesh_mm, const CutLayout& layout, const MoldOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  validate(options);
  const MeshFingerprint actual = mesh_fingerprint(mesh_mm);
  if (!same_mesh(layout.mesh, actual))
    throw UsageError("the cut layout was made for another mesh (layout: '" + layout.mesh_file + "', " +
                     describe(layout.mesh) + "; this mesh at scale " + std::to_string(layout.scale_to_mm) +
                     " mm/unit: " + describe(actual) +
                     "); pass the mesh the layout names, or run the Unfolder on this mesh again");
  if (mesh_mm.triangles.empty()) throw InvalidMesh("moldgen: the mesh has no faces");

  MoldResult result;
  const double t = options.shell_thickness_mm;
  const double largest = bounding_box(mesh_mm).size().maxCoeff();
  if (options.voxel_mm > 0) {
    result.voxel_mm = options.voxel_mm;
    result.voxel_reason = "given by --voxel-mm";
  } else {
    const double for_gap = options.cut_gap_mm / 1.2, for_wall = t / 8.0;
    result.voxel_mm = std::min(for_gap, for_wall);
    char reason[160];
    std::snprintf(reason, sizeof reason, "%s (cut gap %.2f mm / 1.2 = %.3f mm, wall %.2f mm / 8 = %.3f mm)",
                  for_gap <= for_wall ? "the cut gap must hold a voxel centre" : "eight voxels across the wall",
                  options.cut_gap_mm, for_gap, t, for_wall);
    result.voxel_reason = reason;
  }
  const double v = result.voxel_mm;
  if (options.openings && !layout.cuts.empty() && v >= options.cut_gap_mm)
    result.warnings.push_back("voxel " + std::to_string(v) + " mm is not finer than the cut gap " +
                              std::to_string(options.cut_gap_mm) + " mm: cuts may come out closed");

  // Orientation, pour hole and vents, on a coarser copy of the cavity surface.
  result.analysis_voxel_mm = options.analysis_voxel_mm > 0 ? options.analysis_voxel_mm : std::max(v, largest / 48.0);
  {
    const double av = result.analysis_voxel_mm;
    const DistanceField coarse(mesh_mm, av, 3 * av, 3 * av);
    result.analysis_surface_mm = coarse.zero_surface();
  }
  VentPlanOptions vent_options = options.vents;
  vent_options.preferred_up = layout.orientation_up.norm() > 0 ? layout.orientation_up : Eigen::Vector3d(0, 0, 1);
  result.vent_plan = plan_vents(result.analysis_surface_mm, vent_options);
  const Eigen::Vector3d up = result.vent_plan.up;
  result.up_mesh_frame = up;
  result.maxima = result.vent_plan.fewest_maxima;
  result.most_maxima = result.vent_plan.most_maxima;
  result.rotation = Eigen::Quaterniond::FromTwoVectors(up, Eigen::Vector3d::UnitZ()).toRotationMatrix();

  // The fine field: outside band deep enough for the wall plus a margin.
  const DistanceField field(mesh_mm, v, t + 4 * v, 4 * v);
  result.band_voxels = field.active_voxels();
  result.cavity_volume_ml = field.inside_volume_ml();
  result.mesh_volume_ml = signed_volume_ml(mesh_mm);
  if (result.cavity_volume_ml <= 0) throw InvalidMesh("moldgen: the mesh encloses no volume; is it closed?");

  // Openings: pour hole at the best maximum, vents at the others (casting order: pour first).
  std::vector<Socket> sockets;
  std::vector<std::uint32_t> opening_vertices{result.vent_plan.pour_vertex};
  opening_vertices.insert(opening_vertices.end(), result.vent_plan.vent_vertices.begin(),
                          result.vent_plan.vent_vertices.end());
  std::vector<std::size_t> cover_count(result.vent_plan.maxima.size(), 0);
  for (const auto& r : result.vent_plan.reachable)
    for (std::uint32_t m : r) ++cover_count[m];
  const double shoulder = options.socket_shoulder_mm;
  for (std::size_t i = 0; i < opening_vertices.size(); ++i) {
    const bool pour = i == 0;
    const Eigen::Vector3d o = field.project_to_surface(result.analysis_surface_mm.positions[opening_vertices[i]]);
    const double hole_r = 0.5 * (pour ? options.pour_hole_diameter_mm : options.vent_hole_diameter_mm);
    const double seat_r = 0.5 * (pour ? options.funnel_socket_diameter_mm : options.straw_socket_diameter_mm);
    const double outer_r = seat_r + options.socket_wall_mm;
    const double top = t + options.socket_height_mm;
    Socket s;
    s.solid = {o, up, outer_r, 0.0, top};
    s.hole = {o, up, hole_r, -t, top + 1.0};
    s.seat = {o, up, seat_r, t + shoulder, top + 1.0};
    sockets.push_back(s);
    MoldOpening opening;
    opening.pour = pour;
    opening.cavity_point_mm = result.rotation * o;
    opening.hole_diameter_mm = 2 * hole_r;
    opening.socket_diameter_mm = 2 * seat_r;
    opening.socket_outer_diameter_mm = 2 * outer_r;
    opening.socket_top_z_mm = opening.cavity_point_mm.z() + top;
    const auto it = std::find(result.vent_plan.maxima.begin(), result.vent_plan.maxima.end(), opening_vertices[i]);
    opening.covered_vertices = cover_count[static_cast<std::size_t>(it - result.vent_plan.maxima.begin())];
    result.openings.push_back(opening);
  }
  // Resin fills the cavity, the holes and the seats up to the funnel seat's rim.
  const double fill_z = result.openings.front().socket_top_z_mm;
  const double pour_r = 0.5 * options.pour_hole_diameter_mm, funnel_r = 0.5 * options.funnel_socket_diameter_mm;
  result.pour_channel_volume_ml = kPi * (pour_r * pour_r * (t + shoulder) +
                                         funnel_r * funnel_r * (options.socket_height_mm - shoulder)) / 1000.0;
  for (std::size_t i = 1; i < result.openings.size(); ++i) {
    const double vent_r = 0.5 * options.vent_hole_diameter_mm, straw_r = 0.5 * options.straw_inner_diameter_mm;
    const double straw_len = std::max(0.0, fill_z - (result.openings[i].cavity_point_mm.z() + t + shoulder));
    result.vent_volume_ml += kPi * (vent_r * vent_r * (t + shoulder) + straw_r * straw_r * straw_len) / 1000.0;
  }
  result.cast_volume_ml = result.cavity_volume_ml + result.pour_channel_volume_ml + result.vent_volume_ml;

  // Cut prisms as segments; pegs on both sides, every peg_spacing_mm along each cut.
  const double tan_half = std::tan(0.5 * options.cut_angle_deg * kPi / 180.0);
  const double half_gap = 0.5 * options.cut_gap_mm;
  const double reach = half_gap + (t + 2 * v) * tan_half + 2 * v;
  struct Segment {
    Eigen::Vector3d a, b;
  };
  std::vector<Segment> segments;
  std::vector<std::vector<Eigen::Vector3d>> polylines;
  for (const Cut& cut : layout.cuts) {
    std::vector<Eigen::Vector3d> pts = cut.points_mm;
    if (pts.empty())
      for (std::uint32_t vi : cut.vertices) {
        if (vi >= mesh_mm.positions.size())
          throw InvalidMesh("cut " + std::to_string(cut.id) + " names vertex " + std::to_string(vi) +
                            " but the mesh has " + std::to_string(mesh_mm.positions.size()));
        pts.push_back(mesh_mm.positions[vi]);
      }
    for (std::size_t i = 1; i < pts.size(); ++i) segments.push_back({pts[i - 1], pts[i]});
    polylines.push_back(std::move(pts));
  }
  // Cuts that pass under a socket also split the socket, along the casting "up".
  std::vector<std::vector<std::uint32_t>> socket_segments(sockets.size());
  for (std::size_t k = 0; k < sockets.size(); ++k)
    for (std::uint32_t i = 0; i < segments.size(); ++i)
      if (segment_distance(sockets[k].solid.base, segments[i].a, segments[i].b) <
          sockets[k].solid.radius + options.shell_thickness_mm + 2.0)
        socket_segments[k].push_back(i);
  PrimitiveGrid segment_grid(4.0);
  for (std::uint32_t i = 0; i < segments.size(); ++i)
    segment_grid.insert(segment_box(segments[i].a, segments[i].b, options.peg_offset_mm), i);
  // A peg whose head would reach into the slot of another cut, or near a socket, would be sliced.
  const double slot_half_width = half_gap + (t + v) * tan_half;
  const double peg_keep_out = std::min(options.peg_offset_mm - 0.05, slot_half_width + options.peg_head_radius_mm + 0.1);
  auto peg_fits = [&](const Eigen::Vector3d& b) {
    if (const auto* near = segment_grid.near(b))
      for (std::uint32_t id : *near)
        if (segment_distance(b, segments[id].a, segments[id].b) < peg_keep_out) return false;
    for (const Socket& s : sockets)
      if ((b - s.solid.base).norm() < s.solid.radius + options.peg_head_radius_mm + 1.0) return false;
    return true;
  };
  std::vector<Peg> pegs;
  for (const std::vector<Eigen::Vector3d>& pts : polylines) {
    if (!options.pegs || pts.size() < 2) continue;
    double length = 0;
    for (std::size_t i = 1; i < pts.size(); ++i) length += (pts[i] - pts[i - 1]).norm();
    for (double s = 0.5 * std::fmod(length, options.peg_spacing_mm) + 0.5 * options.peg_spacing_mm; s < length;
         s += options.peg_spacing_mm) {
      double walked = 0;
      std::size_t i = 1;
      while (i + 1 < pts.size() && walked + (pts[i] - pts[i - 1]).norm() < s) {
        walked += (pts[i] - pts[i - 1]).norm();
        ++i;
      }
      const Eigen::Vector3d seg = pts[i] - pts[i - 1];
      const double len = seg.norm();
      if (len == 0) continue;
      const Eigen::Vector3d q = pts[i - 1] + std::clamp((s - walked) / len, 0.0, 1.0) * seg;
      const Eigen::Vector3d n = field.gradient(q);
      const Eigen::Vector3d side = n.cross(seg / len).normalized();
      for (double sign : {1.0, -1.0}) {
        const Eigen::Vector3d b = field.project_to_surface(q + sign * options.peg_offset_mm * side);
        if (!peg_fits(b)) continue;
        const Eigen::Vector3d nb = field.gradient(b);
        Peg peg;
        peg.a = b + 0.5 * t * nb;
        peg.b = b + (t + options.peg_height_mm - options.peg_head_radius_mm) * nb;
        peg.radius = options.peg_radius_mm;
        peg.head_radius = options.peg_head_radius_mm;
        pegs.push_back(peg);
      }
    }
  }
  if (!options.openings) {
    segments.clear();
    pegs.clear();
    sockets.clear();
  }
  result.pegs = pegs.size();

  // Primitive ids: [0, segments) cut segments, then pegs, then sockets.
  PrimitiveGrid grid(std::max(2.0, 4 * reach));
  const auto n_seg = static_cast<std::uint32_t>(segments.size());
  const auto n_peg = static_cast<std::uint32_t>(pegs.size());
  for (std::uint32_t i = 0; i < n_seg; ++i) grid.insert(segment_box(segments[i].a, segments[i].b, t + reach), i);  // the whole wall above it
  std::vector<Box3> extra_boxes;
  for (std::uint32_t i = 0; i < n_peg; ++i) {
    grid.insert(inflate(pegs[i].box(), 2 * v), n_seg + i);
    extra_boxes.push_back(pegs[i].box());
  }
  for (std::uint32_t i = 0; i < sockets.size(); ++i) {
    const Box3 box = sockets[i].solid.box();
    const Box3 hole_box = sockets[i].hole.box();
    const Box3 all{box.min.cwiseMin(hole_box.min), box.max.cwiseMax(hole_box.max)};
    grid.insert(inflate(all, 2 * v), n_seg + n_peg + i);
    extra_boxes.push_back(all);
  }

  const DerivedField mold_field = [&](const Eigen::Vector3d& p, float phi_f) -> float {
    const double phi = phi_f;
    double value = std::max(phi - t, -phi);
    const std::vector<std::uint32_t>* near = grid.near(p);
    if (!near) return static_cast<float>(value);
    double socket = std::numeric_limits<double>::max(), peg = std::numeric_limits<double>::max();
    for (std::uint32_t id : *near) {
      if (id < n_seg) continue;
      if (id < n_seg + n_peg) peg = std::min(peg, pegs[id - n_seg].sdf(p));
      else socket = std::min(socket, sockets[id - n_seg - n_peg].solid.sdf(p));
    }
    value = std::min(value, std::max(socket, -phi));
    // Cut prism: the lateral distance is measured on the surface, from the foot point of p
    // (p moved down the distance gradient onto the object) to the cut polyline.
    const double h = std::max(phi, 0.0);
    const double half_width = half_gap + std::min(h, t + v) * tan_half;
    bool have_foot = false;
    Eigen::Vector3d foot;
    for (std::uint32_t id : *near) {
      if (id < n_seg) {
        if (segment_distance(p, segments[id].a, segments[id].b) > h + half_width + v) continue;
        if (!have_foot) {
          foot = p - phi * field.gradient(p);
          have_foot = true;
        }
        value = std::max(value, half_width - segment_distance(foot, segments[id].a, segments[id].b));
      } else if (id >= n_seg + n_peg) {
        const std::size_t k = id - n_seg - n_peg;
        const Socket& s = sockets[k];
        if (!socket_segments[k].empty() && s.solid.sdf(p) < 2 * v && phi > 0.5 * t) {
          auto flat = [&](const Eigen::Vector3d& x) -> Eigen::Vector3d { return x - x.dot(up) * up; };
          for (std::uint32_t seg : socket_segments[k])
            value = std::max(value, slot_half_width -
                                        segment_distance(flat(p), flat(segments[seg].a), flat(segments[seg].b)));
        }
        value = std::max(value, -s.hole.sdf(p));
        value = std::max(value, -s.seat.sdf(p));
      }
    }
    // Pegs last: the slot of their own cut may brush a peg's head where the surface is convex
    // (a cut would slice it off), but a peg never reaches across the cut's centre line.
    return static_cast<float>(std::min(value, std::max(peg, -phi)));
  };
  IndexedMesh contoured = field.contour_derived(extra_boxes, mold_field);
  result.welded_faces_removed = weld_single_precision(contoured);
  IndexedMesh mold =
      drop_fragments(contoured, options.min_fragment_mm3, &result.dropped_fragments, &result.piece_volumes_ml);
  if (result.dropped_fragments)
    result.warnings.push_back("dropped " + std::to_string(result.dropped_fragments) +
                              " loose fragment(s) smaller than " + std::to_string(options.min_fragment_mm3) +
                              " mm3 (slivers between crossing cuts, slots and sockets)");
  for (Eigen::Vector3d& p : mold.positions) p = result.rotation * p;
  result.mold_mm = std::move(mold);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace flexcast
