#include "planner/moldgen/mold_generator.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <numbers>
#include <unordered_map>

#include "planner/errors.h"
#include "planner/moldgen/cut_sheet.h"
#include "planner/moldgen/distance_field.h"
#include "planner/moldgen/lean_mesh.h"
#include "planner/moldgen/mold_geometry.h"
#include "planner/text_format.h"

namespace flexcast {
namespace {

using mold_detail::inflate;
using mold_detail::PrimitiveGrid;
using mold_detail::segment_box;
using mold_detail::segment_distance;

constexpr double kPi = std::numbers::pi;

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
  std::size_t polyline = 0;  // index of the cut it closes (in the layout's order)
};

struct Socket {
  Cylinder solid, hole, seat;
};

// Height of a socket column from `z` (along up, from the base) to the rim.
double z1_minus(const Socket& s, double z) {
  return std::max(0.0, s.solid.z1 - z);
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
    const Key k{static_cast<float>(mesh.positions[v].x()),
                static_cast<float>(mesh.positions[v].y()),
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
                              (static_cast<std::uint64_t>(sorted[1]) << 21) ^
                              static_cast<std::uint64_t>(sorted[2]);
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
      throw InvalidOption(name,
                          "must be a positive number of millimetres, got " + std::to_string(v));
  };
  positive(o.shell_thickness_mm, "shell_thickness_mm");
  positive(o.cut_gap_mm, "cut_gap_mm");
  if (o.voxel_mm < 0)
    throw InvalidOption("voxel_mm",
                        "must be positive (or 0 to choose), got " + std::to_string(o.voxel_mm));
  if (!(o.mesh_error_mm >= 0 && o.mesh_error_mm <= 0.5))
    throw InvalidOption("mesh_error_mm", "must be in [0, 0.5] (0: full resolution), got " +
                                             std::to_string(o.mesh_error_mm));
  if (!(o.mesh_tolerance_mm >= 0 && std::isfinite(o.mesh_tolerance_mm)))
    throw InvalidOption("mesh_tolerance_mm",
                        "must be 0 (every voxel's triangles) or more mm, got " +
                            std::to_string(o.mesh_tolerance_mm));
  if (!(o.cut_angle_deg >= 0 && o.cut_angle_deg < 120))
    throw InvalidOption("cut_angle_deg",
                        "must be in [0, 120), got " + std::to_string(o.cut_angle_deg));
  positive(o.peg_spacing_mm, "peg_spacing_mm");
  positive(o.pour_hole_diameter_mm, "pour_hole_diameter_mm");
  positive(o.vent_hole_diameter_mm, "vent_hole_diameter_mm");
  if (o.funnel_socket_diameter_mm < o.pour_hole_diameter_mm ||
      o.straw_socket_diameter_mm < o.vent_hole_diameter_mm)
    throw UsageError("a socket must be at least as wide as the hole under it");
}

// The voxel must let the thinnest slot, the cut gap at the inner surface, separate the two sides
// whatever its direction: a slot of width w keeps every grid edge, face diagonal and cube
// diagonal from joining solid voxels on both sides when w > sqrt(3) voxels (1.8 with margin).
void choose_voxel(const MoldOptions& options, MoldResult* result) {
  if (options.voxel_mm > 0) {
    result->voxel_mm = options.voxel_mm;
    result->voxel_reason = "given by --voxel-mm";
  } else {
    const double for_gap = options.cut_gap_mm / 1.8, for_wall = options.shell_thickness_mm / 8.0;
    result->voxel_mm = std::min(for_gap, for_wall);
    char reason[200];
    std::snprintf(
        reason, sizeof reason, "%s (cut gap %.2f mm / 1.8 = %.3f mm, wall %.2f mm / 8 = %.3f mm)",
        for_gap <= for_wall ? "a slot of the cut gap must separate voxels in any direction"
                            : "eight voxels across the wall",
        options.cut_gap_mm, for_gap, options.shell_thickness_mm, for_wall);
    result->voxel_reason = reason;
  }
  result->cut_gap_mm = options.cut_gap_mm;
  if (!options.openings || result->voxel_mm * 1.8 <= options.cut_gap_mm * (1 + 1e-9)) return;
  if (options.widen_gap_to_voxel) {
    result->cut_gap_mm = 1.8 * result->voxel_mm;
    result->warnings.push_back(
        "cut gap widened from " + std::to_string(options.cut_gap_mm) + " to " +
        std::to_string(result->cut_gap_mm) + " mm: a slot narrower than 1.8 voxels of " +
        std::to_string(result->voxel_mm) + " mm can close; use a finer voxel_mm");
  } else {
    result->warnings.push_back(
        "voxel " + std::to_string(result->voxel_mm) + " mm is too coarse for the cut gap " +
        std::to_string(options.cut_gap_mm) + " mm (needs gap > 1.8 voxels): cuts may close");
  }
}

// Orientation, pour hole and vents, on a coarser copy of the cavity surface.
void plan_orientation(const IndexedMesh& mesh_mm, const CutLayout& layout,
                      const MoldOptions& options, MoldResult* result) {
  const double largest = bounding_box(mesh_mm).size().maxCoeff();
  result->analysis_voxel_mm = options.analysis_voxel_mm > 0
                                  ? options.analysis_voxel_mm
                                  : std::max(result->voxel_mm, largest / 48.0);
  {
    const double av = result->analysis_voxel_mm;
    const DistanceField coarse(mesh_mm, av, 3 * av, 3 * av);
    result->analysis_surface_mm = coarse.zero_surface();
  }
  VentPlanOptions vent_options = options.vents;
  vent_options.preferred_up =
      layout.orientation_up.norm() > 0 ? layout.orientation_up : Eigen::Vector3d(0, 0, 1);
  result->vent_plan = plan_vents(result->analysis_surface_mm, vent_options);
  const Eigen::Vector3d up = result->vent_plan.up;
  result->up_mesh_frame = up;
  result->maxima = result->vent_plan.fewest_maxima;
  result->most_maxima = result->vent_plan.most_maxima;
  result->rotation =
      Eigen::Quaterniond::FromTwoVectors(up, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

// Openings: pour hole at the best maximum, vents at the others (casting order: pour first), and
// the resin they hold up to the funnel seat's rim.
std::vector<Socket> make_sockets(const DistanceField& field, const MoldOptions& options,
                                 MoldResult* result) {
  const double t = options.shell_thickness_mm, shoulder = options.socket_shoulder_mm;
  const Eigen::Vector3d up = result->up_mesh_frame;
  std::vector<Socket> sockets;
  std::vector<std::uint32_t> opening_vertices{result->vent_plan.pour_vertex};
  opening_vertices.insert(opening_vertices.end(), result->vent_plan.vent_vertices.begin(),
                          result->vent_plan.vent_vertices.end());
  std::vector<std::size_t> cover_count(result->vent_plan.maxima.size(), 0);
  for (const auto& r : result->vent_plan.reachable)
    for (std::uint32_t m : r) ++cover_count[m];
  for (std::size_t i = 0; i < opening_vertices.size(); ++i) {
    const bool pour = i == 0;
    const Eigen::Vector3d o =
        field.project_to_surface(result->analysis_surface_mm.positions[opening_vertices[i]]);
    const double hole_r =
        0.5 * (pour ? options.pour_hole_diameter_mm : options.vent_hole_diameter_mm);
    const double seat_r =
        0.5 * (pour ? options.funnel_socket_diameter_mm : options.straw_socket_diameter_mm);
    const double outer_r = seat_r + options.socket_wall_mm;
    const double top = t + options.socket_height_mm;
    Socket s;
    s.solid = {o, up, outer_r, -t, top};  // from a wall below: its rim never grazes the shell
    s.hole = {o, up, hole_r, -t, top + 1.0};
    s.seat = {o, up, seat_r, t + shoulder, top + 1.0};
    sockets.push_back(s);
    MoldOpening opening;
    opening.pour = pour;
    opening.cavity_point_mm = result->rotation * o;
    opening.hole_diameter_mm = 2 * hole_r;
    opening.socket_diameter_mm = 2 * seat_r;
    opening.socket_outer_diameter_mm = 2 * outer_r;
    opening.socket_top_z_mm = opening.cavity_point_mm.z() + top;
    const auto& maxima = result->vent_plan.maxima;
    const auto it = std::find(maxima.begin(), maxima.end(), opening_vertices[i]);
    if (it != maxima.end())
      opening.covered_vertices = cover_count[static_cast<std::size_t>(it - maxima.begin())];
    result->openings.push_back(opening);
  }
  const double fill_z = result->openings.front().socket_top_z_mm;
  const double pour_r = 0.5 * options.pour_hole_diameter_mm,
               funnel_r = 0.5 * options.funnel_socket_diameter_mm;
  result->pour_channel_volume_ml = kPi *
                                   (pour_r * pour_r * (t + shoulder) +
                                    funnel_r * funnel_r * (options.socket_height_mm - shoulder)) /
                                   1000.0;
  for (std::size_t i = 1; i < result->openings.size(); ++i) {
    const double vent_r = 0.5 * options.vent_hole_diameter_mm,
                 straw_r = 0.5 * options.straw_inner_diameter_mm;
    const double straw_len =
        std::max(0.0, fill_z - (result->openings[i].cavity_point_mm.z() + t + shoulder));
    result->vent_volume_ml +=
        kPi * (vent_r * vent_r * (t + shoulder) + straw_r * straw_r * straw_len) / 1000.0;
  }
  result->cast_volume_ml =
      result->cavity_volume_ml + result->pour_channel_volume_ml + result->vent_volume_ml;
  return sockets;
}

std::vector<std::vector<Eigen::Vector3d>> cut_polylines(const IndexedMesh& mesh_mm,
                                                        const CutLayout& layout) {
  std::vector<std::vector<Eigen::Vector3d>> polylines;
  for (const Cut& cut : layout.cuts) {
    std::vector<Eigen::Vector3d> pts = cut.points_mm;
    if (pts.empty())
      for (std::uint32_t vi : cut.vertices) {
        if (vi >= mesh_mm.positions.size())
          throw InvalidMesh("cut " + std::to_string(cut.id) + " names vertex " +
                            std::to_string(vi) + " but the mesh has " +
                            std::to_string(mesh_mm.positions.size()));
        pts.push_back(mesh_mm.positions[vi]);
      }
    polylines.push_back(std::move(pts));
  }
  return polylines;
}

// A peg stands clear of every slot (it is added after the slots, so a peg in a slot would close
// the cut) and of every socket.
bool peg_fits(const Peg& peg, const CutSheets& sheets, const std::vector<Socket>& sockets,
              double voxel_mm) {
  for (int i = 0; i <= 8; ++i) {
    const Eigen::Vector3d x = peg.a + (i / 8.0) * (peg.b - peg.a);
    if (sheets.slot_value(x, 1e9) > -(peg.head_radius + 2 * voxel_mm)) return false;
    if (sheets.piece_split_value(x) > -(peg.head_radius + 2 * voxel_mm)) return false;
  }
  for (const Socket& s : sockets)
    if (s.solid.sdf(peg.b) < peg.head_radius + 1.0) return false;
  return true;
}

// Pegs on both sides of every cut, every peg_spacing_mm along it.
std::vector<Peg> place_pegs(const std::vector<std::vector<Eigen::Vector3d>>& polylines,
                            const DistanceField& field, const CutSheets& sheets,
                            const std::vector<Socket>& sockets, const MoldOptions& options,
                            double voxel_mm) {
  std::vector<Peg> pegs;
  const double t = options.shell_thickness_mm;
  for (std::size_t k = 0; k < polylines.size(); ++k) {
    const std::vector<Eigen::Vector3d>& pts = polylines[k];
    if (!options.pegs || pts.size() < 2) continue;
    double length = 0;
    for (std::size_t i = 1; i < pts.size(); ++i) length += (pts[i] - pts[i - 1]).norm();
    for (double s = 0.5 * std::fmod(length, options.peg_spacing_mm) + 0.5 * options.peg_spacing_mm;
         s < length; s += options.peg_spacing_mm) {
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
      const Eigen::Vector3d side = field.gradient(q).cross(seg / len).normalized();
      for (double sign : {1.0, -1.0}) {
        const Eigen::Vector3d b = field.project_to_surface(q + sign * options.peg_offset_mm * side);
        const Eigen::Vector3d nb = field.gradient(b);
        Peg peg;
        peg.a = b + 0.5 * t * nb;
        peg.b = b + (t + options.peg_height_mm - options.peg_head_radius_mm) * nb;
        peg.radius = options.peg_radius_mm;
        peg.head_radius = options.peg_head_radius_mm;
        peg.polyline = k;
        if (peg_fits(peg, sheets, sockets, voxel_mm)) pegs.push_back(peg);
      }
    }
  }
  return pegs;
}

// The mold solid: shell, sockets, slots, holes, pegs; negative inside.
struct MoldField {
  const DistanceField& field;
  const CutSheets& sheets;
  const std::vector<Socket>& sockets;
  const std::vector<Peg>& pegs;
  double wall_mm;
  PrimitiveGrid grid{4.0};  // ids: pegs, then sockets
  std::vector<Box3> boxes;  // region beyond the band the contour must cover

  MoldField(const DistanceField& f, const CutSheets& s, const std::vector<Socket>& so,
            const std::vector<Peg>& p, double t)
      : field(f), sheets(s), sockets(so), pegs(p), wall_mm(t) {
    const double v = field.voxel_mm();
    for (std::uint32_t i = 0; i < pegs.size(); ++i) {
      grid.insert(inflate(pegs[i].box(), 2 * v), i);
      boxes.push_back(pegs[i].box());
    }
    for (std::uint32_t i = 0; i < sockets.size(); ++i) {
      const Box3 box = sockets[i].solid.box(), hole = sockets[i].hole.box();
      const Box3 all{box.min.cwiseMin(hole.min), box.max.cwiseMax(hole.max)};
      grid.insert(inflate(all, 2 * v), static_cast<std::uint32_t>(pegs.size()) + i);
      boxes.push_back(all);
    }
  }
  float operator()(const Eigen::Vector3d& p, float phi_f) const {
    const double phi = phi_f;
    double value = std::max(phi - wall_mm, -phi);
    const std::vector<std::uint32_t>* near = grid.near(p);
    double peg = std::numeric_limits<double>::max();
    if (near)
      for (std::uint32_t id : *near)
        if (id >= pegs.size())
          value = std::min(value, std::max(sockets[id - pegs.size()].solid.sdf(p), -phi));
    value = std::max(value, sheets.slot_value(p, phi));
    if (near)
      for (std::uint32_t id : *near) {
        if (id < pegs.size()) {
          peg = std::min(peg, pegs[id].sdf(p));
          continue;
        }
        const Socket& s = sockets[id - pegs.size()];
        value = std::max({value, -s.hole.sdf(p), -s.seat.sdf(p)});
      }
    return static_cast<float>(std::min(value, std::max(peg, -phi)));
  }
};

std::string point_text(const Eigen::Vector3d& p) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%.2f, %.2f, %.2f) mm", p.x(), p.y(), p.z());
  return buf;
}

// Self-check, part 1: every cut open at every probe (positions given in the casting frame).
void check_cuts(const std::vector<CutOpening>& openings, const Eigen::Matrix3d& rotation,
                MoldResult* result) {
  for (const CutOpening& c : openings) {
    if (!c.closed_somewhere) continue;
    char buf[320];
    std::snprintf(buf, sizeof buf,
                  "cut %u is closed at %.1f mm of its %.1f mm, %.0f %% into the wall, at %s in the "
                  "mold frame "
                  "(open along %.1f mm)",
                  c.cut, c.first_closed_along_mm, c.length_mm, 100 * c.first_closed_depth_fraction,
                  point_text(rotation * c.first_closed_point_mm).c_str(), c.open_length_mm);
    result->check_failures.push_back(buf);
  }
}

// Self-check, part 2: one component per layout piece, with the piece's volume.
void check_pieces(const std::vector<MoldComponent>& components,
                  const std::vector<double>& expected_ml, const CutLayout& layout,
                  const MoldOptions& options, MoldResult* result) {
  std::vector<std::size_t> count(expected_ml.size(), 0);
  std::size_t voids = 0, specks = 0;
  double void_mm3 = 0, speck_mm3 = 0;
  // Below a cube of the cut gap (the printer's tolerance, seed 2.3) a print does not reproduce a
  // fragment; smaller ones are kept in the mesh and reported, larger ones fail the check.
  const double speck_limit_mm3 = std::pow(result->cut_gap_mm, 3);
  for (const MoldComponent& c : components) {
    const std::string where = point_text(result->rotation * c.centroid_mm);
    if (c.volume_ml < 0) {  // a closed void inside the wall, not a piece (see below)
      ++voids, void_mm3 -= 1000 * c.volume_ml;
      continue;
    }
    if (1000 * c.volume_ml < speck_limit_mm3) {
      ++specks, speck_mm3 += 1000 * c.volume_ml;
      continue;
    }
    if (c.piece < 0) {
      result->check_failures.push_back(
          "a loose fragment of " + format_number(c.volume_ml * 1000, 3) +
          " mm³ touches no cavity surface, around " + where + " in the mold frame");
      continue;
    }
    ++count[c.piece];
    if (c.other_piece >= 0 && c.other_piece_samples * 50 > c.inner_samples)
      for (std::size_t j = 0; j < c.junctions_mm.size();
           ++j) {  // every place the pieces are joined
        const CutPlace place = nearest_cut_place(layout, c.junctions_mm[j]);
        result->check_failures.push_back(
            "piece " + std::to_string(c.piece) +
            "'s mold component is joined to another piece across cut " + std::to_string(place.cut) +
            " at " + format_number(place.along_mm, 3) + " mm along it, " +
            point_text(result->rotation * c.junctions_mm[j]) + " in the mold frame, " +
            format_number(place.distance_mm, 2) + " mm from it (" +
            (c.junction_edges[j]
                 ? std::to_string(c.junction_edges[j]) + " cavity edges cross the cut there)"
                 : std::string("through the wall: the slot is open at the cavity surface)")));
      }
    const double want = expected_ml[c.piece];
    if (std::abs(c.volume_ml - want) > options.volume_tolerance * want)
      result->check_failures.push_back(
          "piece " + std::to_string(c.piece) + " has " + format_number(c.volume_ml, 4) +
          " ml of TPU, expected " + format_number(want, 4) + " ml within " +
          format_number(100 * options.volume_tolerance, 3) + " % (component around " + where + ")");
  }
  // Where the wall is a wall thickness from several parts of the object at once (the medial axis
  // of a concave region), the distance can peak just above the wall: the offset closes over a
  // pocket a voxel wide. It is inside the solid, adds no piece and changes no volume measurably.
  if (voids)
    result->warnings.push_back(
        std::to_string(voids) + (voids == 1 ? " closed pocket of " : " closed pockets of ") +
        format_number(void_mm3, 3) +
        " mm³ in all inside the wall (where the offset closes over a concave region)");
  if (specks)
    result->warnings.push_back(std::to_string(specks) + (specks == 1 ? " speck" : " specks") +
                               " smaller than a cube of the cut gap, " +
                               format_number(speck_mm3, 3) +
                               " mm³ in all (left where a slot grazes a socket's wall)");
  for (std::size_t k = 0; k < count.size(); ++k)
    if (count[k] != 1)
      result->check_failures.push_back("layout piece " + std::to_string(k) + " came out as " +
                                       std::to_string(count[k]) + " mold components");
}

// Material the shell does not account for, placed where it stands: pegs, and the sockets as
// columns from the shell's outer surface (phi = wall) up to the rim, less the seat, the hole and
// the columns a slot runs through. The hole through the shell itself is carved out of the wall
// where expected_piece_volumes_ml samples it (a hole on a cut takes from both pieces).
std::vector<AttachedVolume> attached_volumes(const std::vector<Peg>& pegs,
                                             const std::vector<Socket>& sockets,
                                             const DistanceField& field, const CutSheets& sheets,
                                             const MoldOptions& o, const Eigen::Vector3d& up) {
  std::vector<AttachedVolume> out;
  const double head = o.peg_head_radius_mm, t = o.shell_thickness_mm, v = field.voxel_mm();
  const double peg_mm3 =
      4.0 / 3.0 * kPi * head * head * head +
      kPi * o.peg_radius_mm * o.peg_radius_mm * std::max(0.0, o.peg_height_mm - 2 * head);
  for (const Peg& p : pegs) out.push_back({p.a, peg_mm3});
  const Eigen::Vector3d e1 = up.unitOrthogonal(), e2 = up.cross(e1);
  constexpr int kAngles = 32, kRadii = 8;
  for (const Socket& s : sockets) {
    const double r0 = s.hole.radius, r1 = s.solid.radius, dr = (r1 - r0) / kRadii;
    for (int i = 0; i < kRadii; ++i)
      for (int j = 0; j < kAngles; ++j) {
        const double r = r0 + (i + 0.5) * dr, a = 2 * kPi * (j + 0.5) / kAngles;
        const Eigen::Vector3d top =
            s.solid.base + r * (std::cos(a) * e1 + std::sin(a) * e2) + s.solid.z1 * up;
        double z = s.solid.z1;  // down from the rim until the column enters the wall
        while (z > s.solid.z0 && field.signed_distance_mm(top - (s.solid.z1 - z) * up) > t)
          z -= 0.5 * v;
        double height = z1_minus(s, z);
        if (r < s.seat.radius) height = std::max(0.0, std::min(height, s.seat.z0 - z));
        const Eigen::Vector3d middle = top - 0.5 * (s.solid.z1 - z) * up;
        if (sheets.slot_value(middle, t + 1) > 0)
          continue;  // a cut's slot runs through this column
        out.push_back({top - (s.solid.z1 - z) * up, height * r * dr * (2 * kPi / kAngles)});
      }
  }
  return out;
}

void record_pieces(const std::vector<MoldComponent>& components,
                   const std::vector<double>& expected_ml, const IndexedMesh& mesh_mm,
                   const CutLayout& layout, MoldResult* result) {
  const std::vector<std::int32_t> piece = piece_of_faces(mesh_mm, layout);
  std::vector<double> area_mm2(expected_ml.size(), 0);
  for (std::size_t f = 0; f < mesh_mm.triangles.size(); ++f) {
    const Triangle& t = mesh_mm.triangles[f];
    area_mm2[piece[f]] += 0.5 * (mesh_mm.positions[t[1]] - mesh_mm.positions[t[0]])
                                    .cross(mesh_mm.positions[t[2]] - mesh_mm.positions[t[0]])
                                    .norm();
  }
  for (const MoldComponent& c : components) {
    if (1000 * c.volume_ml < std::pow(result->cut_gap_mm, 3))
      continue;  // pockets and specks (check_pieces)
    PrintedPiece p;
    p.piece = c.piece;
    p.volume_ml = c.volume_ml;
    if (c.piece >= 0)
      p.expected_volume_ml = expected_ml[c.piece], p.area_cm2 = area_mm2[c.piece] / 100.0;
    result->pieces.push_back(p);
    result->piece_volumes_ml.push_back(c.volume_ml);
  }
}

// Where the decimation keeps its finer bound (issue 18): off the plain inner and outer surfaces
// (slot walls, pegs, sockets) and on or beside a slot's rim; `phi` is the object's signed distance.
bool keeps_detail(const Eigen::Vector3d& p, double phi, double t, double v,
                  const CutSheets& sheets) {
  return (std::abs(phi) > 2 * v && std::abs(phi - t) > 2 * v) || sheets.slot_value(p, phi) > -3 * v;
}

// The mold's contour: adaptive within o.mesh_tolerance_mm of the full-resolution one (large
// triangles where the normals agree, finer wherever a triangle strays), and every voxel's
// triangles on a slot's walls and within three voxels of them, so the cut gap is the full one's.
ContourOptions lean_contour(const CutSheets& sheets, const MoldOptions& o, double v) {
  ContourOptions contour;
  contour.max_error_mm = o.mesh_tolerance_mm;
  contour.detail = [&sheets, v](const Eigen::Vector3d& p, float phi) {
    return sheets.slot_value(p, phi) > -3 * v;
  };
  return contour;
}

// The contoured mold decimated (lean_mesh.h): vertices where keeps_detail keep the finer bound. A
// mesh the decimater cannot take is kept whole, with a warning.
IndexedMesh make_lean(IndexedMesh mold, const DistanceField& field, const CutSheets& sheets,
                      const MoldOptions& o, MoldResult* result) {
  result->full_faces = mold.triangles.size();
  if (o.mesh_error_mm <= 0) return mold;
  const double t = o.shell_thickness_mm, v = field.voxel_mm();
  std::vector<char> fine(mold.positions.size(), 0);
  for (std::size_t i = 0; i < fine.size(); ++i)
    fine[i] =
        keeps_detail(mold.positions[i], field.signed_distance_mm(mold.positions[i]), t, v, sheets);
  LeanMeshOptions lean;
  lean.max_error_mm = o.mesh_error_mm;
  try {
    LeanMeshResult r = make_lean_mesh(mold, fine, lean);
    result->lean_seconds = r.seconds;
    return std::move(r.mesh);
  } catch (const InvalidMesh& e) {
    result->warnings.push_back(std::string(e.what()) + "; the mold is written at full resolution");
    return mold;
  }
}

void throw_if_failed(const MoldOptions& options, const MoldResult& result) {
  if (!options.check || result.check_failures.empty()) return;
  std::string message = "moldgen: the mold failed its own check (" +
                        std::to_string(result.check_failures.size()) +
                        " problem(s)): " + result.check_failures.front();
  for (std::size_t i = 1; i < std::min<std::size_t>(result.check_failures.size(), 4); ++i)
    message += "; " + result.check_failures[i];
  message += "; a finer voxel_mm or a wider cut_gap_mm may help, or re-run the Unfolder";
  throw InvalidMold(message);
}

}  // namespace

MoldResult run_moldgen(const IndexedMesh& mesh_mm, const CutLayout& layout,
                       const MoldOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  validate(options);
  const MeshFingerprint actual = mesh_fingerprint(mesh_mm);
  if (!same_mesh(layout.mesh, actual))
    throw UsageError("the cut layout was made for another mesh (layout: '" + layout.mesh_file +
                     "', " + describe(layout.mesh) + "; this mesh at scale " +
                     std::to_string(layout.scale_to_mm) + " mm/unit: " + describe(actual) +
                     "); pass the mesh the layout names, or run the Unfolder on this mesh again");
  if (mesh_mm.triangles.empty()) throw InvalidMesh("moldgen: the mesh has no faces");

  MoldResult result;
  const double t = options.shell_thickness_mm;
  choose_voxel(options, &result);
  const double v = result.voxel_mm;
  plan_orientation(mesh_mm, layout, options, &result);
  const DistanceField field(mesh_mm, v, t + 4 * v, 4 * v);  // outside band: the wall plus a margin
  result.band_voxels = field.active_voxels();
  result.cavity_volume_ml = field.inside_volume_ml();
  result.mesh_volume_ml = signed_volume_ml(mesh_mm);
  if (result.cavity_volume_ml <= 0)
    throw InvalidMesh("moldgen: the mesh encloses no volume; is it closed?");
  std::vector<Socket> sockets = make_sockets(field, options, &result);

  CutLayout cuts = layout;
  if (!options.openings) cuts.cuts.clear();
  std::vector<SheetSocket> sheet_sockets;
  for (const Socket& s : sockets)
    sheet_sockets.push_back({s.solid.base, s.solid.radius, s.solid.z1, -s.solid.z0});
  const CutSheets sheets(mesh_mm, cuts, field, result.up_mesh_frame, sheet_sockets,
                         {result.cut_gap_mm, options.cut_angle_deg, t, v});
  std::vector<Peg> pegs =
      place_pegs(cut_polylines(mesh_mm, cuts), field, sheets, sockets, options, v);
  if (!options.openings) sockets.clear();
  result.pegs = pegs.size();

  const std::vector<SheetProbe> probes = sheets.probes();
  std::vector<Eigen::Vector3d> probe_points;
  for (const SheetProbe& p : probes) probe_points.push_back(p.point_mm);
  std::vector<double> probe_values;
  const MoldField mold_field(field, sheets, sockets, pegs, t);
  IndexedMesh mold = field.contour_derived(
      mold_field.boxes, [&](const Eigen::Vector3d& p, float phi) { return mold_field(p, phi); },
      probe_points, &probe_values, lean_contour(sheets, options, v));
  result.welded_faces_removed = weld_single_precision(mold);
  mold = make_lean(std::move(mold), field, sheets, options, &result);

  result.cut_openings = measure_cut_openings(cuts, probes, probe_values);
  for (const Peg& peg : pegs)  // the report's table of cuts lists the pegs of every cut
    for (CutOpening& c : result.cut_openings)
      if (c.cut == cuts.cuts[peg.polyline].id) ++c.pegs;
  check_cuts(result.cut_openings, result.rotation, &result);
  const std::vector<double> expected_ml = expected_piece_volumes_ml(
      mesh_mm, cuts, field, t,
      [&](const Eigen::Vector3d& p, double phi) {  // the slots and the holes under the sockets
        double carved = sheets.slot_value(p, phi);
        for (const Socket& s : sockets) carved = std::max(carved, -s.hole.sdf(p));
        return carved;
      },
      attached_volumes(pegs, sockets, field, sheets, options, result.up_mesh_frame));
  const std::vector<MoldComponent> components = attribute_components(mold, mesh_mm, cuts, field);
  record_pieces(components, expected_ml, mesh_mm, cuts, &result);
  check_pieces(components, expected_ml, cuts, options, &result);
  throw_if_failed(options, result);

  for (Eigen::Vector3d& p : mold.positions) p = result.rotation * p;
  result.mold_mm = std::move(mold);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace flexcast
