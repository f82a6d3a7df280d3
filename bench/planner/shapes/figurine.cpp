#include "bench/planner/shapes/figurine.h"

#include <openvdb/openvdb.h>
#include <openvdb/tools/SignedFloodFill.h>
#include <openvdb/tools/VolumeToMesh.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <random>
#include <vector>

namespace flexcast::shapes {
namespace {

using Eigen::Vector3d;

// A capsule: the points within `radius` of the segment a-b.
struct Capsule {
  Vector3d a, b;
  double radius;
};

// An ellipsoid centred at `centre` with semi-axes `radii` along x, y, z.
struct Ellipsoid {
  Vector3d centre, radii;
};

// An ellipsoid's half-width along one axis (radius `r`) at offsets `u`, `v` from its centre along
// the other two (radii `ru`, `rv`): how far a part must stand off to clear it.
double half_width(double u, double v, double ru, double rv, double r) {
  const double s = 1 - std::pow(u / ru, 2) - std::pow(v / rv, 2);
  return s > 0 ? r * std::sqrt(s) : 0;
}

// The point `clearance_mm` out of the ellipsoid along its outward normal at surface point
// `surface`: on a convex body that surface point stays the nearest, so the clearance is exact.
Vector3d clear_of(const Ellipsoid& e, const Vector3d& surface, double clearance_mm,
                  Vector3d* normal) {
  const Vector3d q = surface - e.centre;
  *normal = q.cwiseQuotient(e.radii.cwiseProduct(e.radii)).normalized();
  return surface + clearance_mm * *normal;
}

double distance(const Capsule& c, const Vector3d& p) {
  const Vector3d ab = c.b - c.a;
  const double t = std::clamp((p - c.a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (p - (c.a + t * ab)).norm() - c.radius;
}

// A bound of the ellipsoid's distance, exact on its axes (good enough near its surface).
double distance(const Ellipsoid& e, const Vector3d& p) {
  const Vector3d q = (p - e.centre).cwiseQuotient(e.radii);
  return (q.norm() - 1.0) * e.radii.minCoeff();
}

// Polynomial smooth minimum (a blend of radius k where two parts meet).
double smooth_min(double a, double b, double k) {
  const double h = std::clamp(0.5 + 0.5 * (b - a) / k, 0.0, 1.0);
  return b * (1 - h) + a * h - k * h * (1 - h);
}

// The parts of a figurine.
struct Body {
  std::vector<Ellipsoid> ellipsoids;
  std::vector<Capsule> capsules;
  double smooth_mm = 3;

  double distance(const Vector3d& p) const {
    double d = 1e9;
    for (const Ellipsoid& e : ellipsoids) d = smooth_min(d, shapes::distance(e, p), smooth_mm);
    for (const Capsule& c : capsules) d = smooth_min(d, shapes::distance(c, p), smooth_mm);
    return d;
  }
};

// A limb of two segments: from `root` through a bent joint to `tip`.
void add_limb(Body& body, const Vector3d& root, const Vector3d& joint, const Vector3d& tip,
              double radius) {
  body.capsules.push_back({root, joint, radius});
  body.capsules.push_back({joint, tip, radius * 0.9});
}

// Where a figurine's horns stand: `base` on the head, the joint `rise` from it and the tip `tip`
// from it (y mirrored for the second horn; the tip reaches back 8 mm more per unit of bend).
struct HornShape {
  Vector3d base, rise, tip;
  double radius_mm;
};

// The figurine's 0, 1 (centred) or 2 horns.
void add_horns(Body& body, const FigurineParams& f, const HornShape& h) {
  for (int k = 0; k < f.horns; ++k) {
    const Vector3d mirror(1, f.horns == 1 ? 0 : (k == 0 ? -1 : 1), 1);
    const Vector3d base = h.base.cwiseProduct(mirror);
    add_limb(body, base, base + h.rise.cwiseProduct(mirror),
             base + h.tip.cwiseProduct(mirror) - Vector3d(8 * f.bend, 0, 0), h.radius_mm);
  }
}

// A tail from `root` curving back over the body: its last segment points at the trunk along the
// normal at `surface` (a point on the trunk), its tip `gap_mm` clear, the joint `joint_mm` out.
void add_tail(Body& body, const Ellipsoid& trunk, const Vector3d& root, const Vector3d& surface,
              double gap_mm, double joint_mm) {
  Vector3d n;
  const Vector3d tip = clear_of(trunk, surface, 0.9 * 3.0 + gap_mm, &n);
  const Vector3d joint = tip + joint_mm * n;
  body.capsules.push_back({root, joint, 3.0});
  body.capsules.push_back({joint, tip, 2.7});
}

Body quadruped(const FigurineParams& f) {
  Body b;
  b.smooth_mm = f.smooth_mm;
  const double r = f.limb_radius_mm;
  const Ellipsoid trunk{{0, 0, 42}, {32, 16, 15}};
  b.ellipsoids.push_back(trunk);
  b.ellipsoids.push_back({{40, 0, 64}, {13, 10, 11}});  // head
  b.capsules.push_back({{26, 0, 48}, {36, 0, 60}, 7});  // neck
  for (int side : {-1, 1}) {
    for (double x : {-20.0, 20.0}) {
      const Vector3d hip(x, side * 9.0, 34);
      const Vector3d foot(x + 2, side * 10.0, r);
      const Vector3d knee = 0.5 * (hip + foot) + Vector3d(-10 * f.bend * (x > 0 ? -1 : 1), 0, 0);
      add_limb(b, hip, knee, foot, r);
    }
  }
  add_horns(b, f, {{42, 5, 72}, {-6, 6, 10}, {-16, 9, 12}, 2.6});
  if (f.tail) {
    const double top = half_width(-12, 0, trunk.radii.x(), trunk.radii.y(), trunk.radii.z());
    add_tail(b, trunk, {-31, 0, 46}, {-12, 0, trunk.centre.z() + top}, f.gap_mm, 10 + 6 * f.bend);
  }
  return b;
}

Body biped(const FigurineParams& f) {
  Body b;
  b.smooth_mm = f.smooth_mm;
  const double r = f.limb_radius_mm;
  const Ellipsoid trunk{{0, 0, 50}, {15, 13, 24}};
  b.ellipsoids.push_back(trunk);
  b.ellipsoids.push_back({{0, 0, 86}, {12, 11, 12}});  // head
  for (int side : {-1, 1}) {
    const Vector3d hip(0, side * 8.0, 32);
    const Vector3d foot(4, side * 9.0, r);
    add_limb(b, hip, 0.5 * (hip + foot) + Vector3d(8 * f.bend, 0, 0), foot, r);
  }
  for (int a = 0; a < f.arms; ++a) {
    const double side = a == 0 ? -1 : 1;
    const Vector3d shoulder(0, side * 14.0, 64);
    // The forearm points back at the trunk along its normal (further round to the front the
    // more it is bent), the hand `gap_mm` clear of it.
    const double sx = trunk.radii.x() * 0.8 * f.bend, sz = 42;
    const double sy =
        half_width(sx, sz - trunk.centre.z(), trunk.radii.x(), trunk.radii.z(), trunk.radii.y());
    Vector3d n;
    const double hand_r = 0.9 * 0.8 * r;
    const Vector3d hand = clear_of(trunk, {sx, side * sy, sz}, hand_r + f.gap_mm, &n);
    const Vector3d elbow = hand + (12 + 2 * r) * n;
    b.capsules.push_back({shoulder, elbow, 0.8 * r});
    b.capsules.push_back({elbow, hand, hand_r});
  }
  add_horns(b, f, {{0, 6, 96}, {-5, 7, 9}, {-12, 10, 10}, 2.4});
  if (f.tail) {
    const double back =
        half_width(0, 62 - trunk.centre.z(), trunk.radii.y(), trunk.radii.z(), trunk.radii.x());
    add_tail(b, trunk, {-13, 0, 34}, {-back, 0, 62}, f.gap_mm, 12 + 6 * f.bend);
  }
  return b;
}

IndexedMesh to_mesh(const openvdb::FloatGrid& grid) {
  std::vector<openvdb::Vec3s> points;
  std::vector<openvdb::Vec3I> triangles;
  std::vector<openvdb::Vec4I> quads;
  openvdb::tools::volumeToMesh(grid, points, triangles, quads, 0.0, 0.0, true);
  IndexedMesh mesh;
  for (const openvdb::Vec3s& p : points) mesh.positions.emplace_back(p.x(), p.y(), p.z());
  for (const openvdb::Vec3I& t : triangles) mesh.triangles.push_back({t[0], t[1], t[2]});
  for (const openvdb::Vec4I& q : quads) {
    mesh.triangles.push_back({q[0], q[1], q[2]});
    mesh.triangles.push_back({q[0], q[2], q[3]});
  }
  // Outward: a positive enclosed volume (divergence theorem).
  double volume = 0;
  for (const Triangle& t : mesh.triangles)
    volume += mesh.positions[t[0]].dot(mesh.positions[t[1]].cross(mesh.positions[t[2]]));
  if (volume < 0)
    for (Triangle& t : mesh.triangles) std::swap(t[1], t[2]);
  return mesh;
}

}  // namespace

FigurineParams random_figurine(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  auto uniform = [&](double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  };
  FigurineParams f;
  f.quadruped = uniform(0, 1) < 0.5;
  f.arms = f.quadruped ? 0 : static_cast<int>(uniform(0, 3));
  f.horns = static_cast<int>(uniform(0, 3));
  f.tail = uniform(0, 1) < 0.5;
  f.limb_radius_mm = uniform(3.5, 6.5);
  f.bend = uniform(0, 1);
  f.gap_mm = uniform(2, 6);  // above smooth_mm / 2, where the blend would fuse the parts
  return f;
}

std::string describe(const FigurineParams& f) {
  char text[200];
  std::snprintf(
      text, sizeof text, "%s, %d arm%s, %d horn%s, %s, limb %.1f mm, bend %.2f, gap %.1f mm",
      f.quadruped ? "quadruped" : "biped", f.arms, f.arms == 1 ? "" : "s", f.horns,
      f.horns == 1 ? "" : "s", f.tail ? "tail" : "no tail", f.limb_radius_mm, f.bend, f.gap_mm);
  return text;
}

IndexedMesh make_figurine(const FigurineParams& params, double voxel_mm) {
  static std::once_flag once;
  std::call_once(once, [] { openvdb::initialize(); });
  const Body body = params.quadruped ? quadruped(params) : biped(params);
  const double band_mm = 3 * voxel_mm;
  openvdb::FloatGrid grid(static_cast<float>(band_mm));
  grid.setTransform(openvdb::math::Transform::createLinearTransform(voxel_mm));
  grid.setGridClass(openvdb::GRID_LEVEL_SET);
  openvdb::FloatGrid::Accessor voxels = grid.getAccessor();
  const Vector3d lo(-70, -50, -2), hi(70, 50, 115);
  const Eigen::Vector3i first = (lo / voxel_mm).array().floor().cast<int>();
  const Eigen::Vector3i last = (hi / voxel_mm).array().ceil().cast<int>();
  for (int i = first.x(); i <= last.x(); ++i)
    for (int j = first.y(); j <= last.y(); ++j)
      for (int k = first.z(); k <= last.z(); ++k) {
        const Vector3d p = Vector3d(i, j, k) * voxel_mm;
        // The ground: a figurine stands on z = 0 (the feet are cut flat there).
        const double d = std::max(body.distance(p), -p.z());
        if (std::abs(d) < band_mm) voxels.setValue({i, j, k}, static_cast<float>(d));
      }
  openvdb::tools::signedFloodFill(grid.tree());
  return to_mesh(grid);
}

}  // namespace flexcast::shapes
