#include "planner/supportgen/support_generator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>

#include "planner/check/mesh_check.h"
#include "planner/errors.h"
#include "planner/io/mesh_writer.h"
#include "planner/moldgen/mold_summary.h"
#include "planner/supportgen/label_bitmap.h"
#include "planner/supportgen/prusa_slicer.h"
#include "tests/helpers/scratch_dir.h"
#include "tests/planner/helpers/test_meshes.h"
#include "tests/planner/moldgen/mold_test_support.h"

namespace flexcast {
namespace {

namespace fs = std::filesystem;

// The sea urchin's mold: arms up and down, several vents.
struct Case {
  MoldResult mold;
  SupportOptions options;
  SupportResult support;
  SupportResult shell;  // the shell of issue 18 (--shell), same options otherwise
  Case() {
    const IndexedMesh urchin = testing::make_sea_urchin(18, 5);
    MoldOptions mo;
    mo.voxel_mm = 0.6;
    mo.shell_thickness_mm = 2.0;
    mo.vents.directions = 300;
    mo.check = false;  // overlapping boxes: no piece volume to expect (as in mold_generator_test)
    mold = run_moldgen(urchin, testing::make_layout(urchin, {}), mo);
    options.openings = mold.openings;
    options.label = "URCHIN";
    support = run_supportgen(mold.mold_mm, options);
    SupportOptions shell_options = options;
    shell_options.shell = true;
    shell = run_supportgen(mold.mold_mm, shell_options);
  }
};

const Case& the_case() {
  static const Case c;
  return c;
}

// The smallest cradle-to-mold gap as a share of clearance_mm: the cradle's contour is sampled on
// a voxel_mm grid, so its vertices may sit a little closer than the height field's clearance.
constexpr double kMeasuredClearanceFloor = 0.9;

// Distance from p to triangle abc (closest point by region, Ericson, Real-Time Collision
// Detection 5.1.5), written here so the test does not use the planner's own geometry.
double point_triangle_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                               const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return (p - a).norm();
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return (p - b).norm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (p - (a + ab * (d1 / (d1 - d3)))).norm();
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return (p - c).norm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (p - (a + ac * (d2 / (d2 - d6)))).norm();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0)
    return (p - (b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6))))).norm();
  const double denom = 1 / (va + vb + vc);
  return (p - (a + ab * (vb * denom) + ac * (vc * denom))).norm();
}

// Faces bucketed by their xy bounding box, for vertical ray tests.
class ColumnIndex {
 public:
  ColumnIndex(const IndexedMesh& mesh, double cell) : mesh_(mesh), cell_(cell) {
    for (std::uint32_t f = 0; f < mesh.triangles.size(); ++f) {
      const Triangle& t = mesh.triangles[f];
      double x0 = 1e9, x1 = -1e9, y0 = 1e9, y1 = -1e9;
      for (std::uint32_t v : t) {
        x0 = std::min(x0, mesh.positions[v].x()), x1 = std::max(x1, mesh.positions[v].x());
        y0 = std::min(y0, mesh.positions[v].y()), y1 = std::max(y1, mesh.positions[v].y());
      }
      for (int i = key(x0); i <= key(x1); ++i)
        for (int j = key(y0); j <= key(y1); ++j) buckets_[{i, j}].push_back(f);
    }
  }
  // Crossings of the ray from p going (almost) straight up.
  int crossings_up(const Eigen::Vector3d& p) const {
    const auto it = buckets_.find({key(p.x()), key(p.y())});
    if (it == buckets_.end()) return 0;
    const Eigen::Vector3d dir = Eigen::Vector3d(1e-4, 2e-4, 1).normalized();
    int n = 0;
    for (std::uint32_t f : it->second) n += testing::inside_by_ray(mesh_, {f}, p, dir);
    return n;
  }
  // Heights where the vertical line through (x, y) crosses a face, unsorted.
  std::vector<double> hits_z(double x, double y) const {
    std::vector<double> out;
    const auto it = buckets_.find({key(x), key(y)});
    if (it == buckets_.end()) return out;
    for (std::uint32_t f : it->second) {
      const Triangle& t = mesh_.triangles[f];
      const Eigen::Vector3d &a = mesh_.positions[t[0]], &b = mesh_.positions[t[1]],
                            &c = mesh_.positions[t[2]];
      const double det = (b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y());
      if (std::abs(det) < 1e-12) continue;
      const double l1 = ((x - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (y - a.y())) / det;
      const double l2 = ((b.x() - a.x()) * (y - a.y()) - (x - a.x()) * (b.y() - a.y())) / det;
      if (l1 < 0 || l2 < 0 || l1 + l2 > 1) continue;
      out.push_back(a.z() + l1 * (b.z() - a.z()) + l2 * (c.z() - a.z()));
    }
    return out;
  }
  // Distance from p to the nearest face whose xy box is within `reach` of p (reach ≤ cell):
  // exact for every face closer than `reach`, `reach` when there is none.
  double distance_within(const Eigen::Vector3d& p, double reach) const {
    double best = reach;
    for (int i = key(p.x() - reach); i <= key(p.x() + reach); ++i)
      for (int j = key(p.y() - reach); j <= key(p.y() + reach); ++j) {
        const auto it = buckets_.find({i, j});
        if (it == buckets_.end()) continue;
        for (std::uint32_t f : it->second) {
          const Triangle& t = mesh_.triangles[f];
          best =
              std::min(best, point_triangle_distance(p, mesh_.positions[t[0]],
                                                     mesh_.positions[t[1]], mesh_.positions[t[2]]));
        }
      }
    return best;
  }

 private:
  int key(double x) const { return static_cast<int>(std::floor(x / cell_)); }
  const IndexedMesh& mesh_;
  double cell_;
  std::map<std::pair<int, int>, std::vector<std::uint32_t>> buckets_;
};

TEST(SupportGenerator, CradleIsClosedManifoldOnAFlatBaseWithoutOverhangsOver45Degrees) {
  const SupportResult& s = the_case().support;
  // (The exact self-intersection test is slow on the cradle's large coplanar regions; it runs
  // on a small cradle below.)
  const MeshCheckResult check = run_mesh_check(s.support_mm, {.find_self_intersections = false});
  EXPECT_TRUE(check.watertight);
  EXPECT_TRUE(check.manifold);
  EXPECT_TRUE(check.outward);
  EXPECT_EQ(check.components, 1u) << "label tab and cradle are one part";
  double bed_area = 0;
  std::size_t rounded_bed_edge = 0;
  for (const Triangle& t : s.support_mm.triangles) {
    const Eigen::Vector3d &a = s.support_mm.positions[t[0]], &b = s.support_mm.positions[t[1]],
                          &c = s.support_mm.positions[t[2]];
    const Eigen::Vector3d n = (b - a).cross(c - a);
    if (n.norm() == 0) continue;
    const double z = (a.z() + b.z() + c.z()) / 3;
    const double zmax = std::max({a.z(), b.z(), c.z()});
    if (zmax - s.base_z_mm < 1e-3) {
      EXPECT_LT(n.normalized().z(), -0.999) << "the base is flat";
      bed_area += 0.5 * n.norm();
    } else if (zmax < s.base_z_mm + the_case().options.voxel_mm &&
               n.normalized().z() < -std::cos(M_PI / 4)) {
      // The contour rounds the bed edge within one voxel of the bed: part of the first layers.
      ++rounded_bed_edge;
    } else {
      EXPECT_GE(n.normalized().z(), -std::cos(M_PI / 4) - 1e-9) << "overhang at z " << z;
    }
  }
  EXPECT_GT(bed_area, 100.0) << "mm2 on the bed";
  EXPECT_LT(rounded_bed_edge, s.support_mm.triangles.size() / 20);
  EXPECT_GT(s.volume_ml, 1.0);
}

TEST(SupportGenerator, MoldSitsInTheCradleWithoutTouchingItAndLiftsStraightOut) {
  const Case& c = the_case();
  const ColumnIndex support(c.support.support_mm, 2.0), mold(c.mold.mold_mm, 2.0);
  // Nothing of the cradle is above any point of the mold: the mold is not inside it and
  // nothing holds it from above.
  std::size_t checked = 0;
  for (std::size_t i = 0; i < c.mold.mold_mm.positions.size(); i += 7, ++checked)
    ASSERT_EQ(support.crossings_up(c.mold.mold_mm.positions[i]), 0) << "mold vertex " << i;
  EXPECT_GT(checked, 1000u);
  for (const Eigen::Vector3d& p : c.support.support_mm.positions)
    ASSERT_EQ(mold.crossings_up(p) % 2, 0);
  // Without touching: the gap, measured from every cradle vertex to the mold's faces, is the
  // clearance the options ask for, down to the contour's sampling error.
  double gap = 1.0;
  std::size_t near = 0;
  for (const Eigen::Vector3d& p : c.support.support_mm.positions) {
    const double d = mold.distance_within(p, 1.0);
    gap = std::min(gap, d);
    near += d < 1.0;
  }
  ::testing::Test::RecordProperty("smallest_gap_um", static_cast<int>(std::lround(gap * 1000)));
  EXPECT_GT(near, 100u) << "the cradle must hug the mold, not stand off";
  EXPECT_GE(gap, kMeasuredClearanceFloor * c.options.clearance_mm) << "the smallest gap, mm";
  EXPECT_LE(gap, c.options.clearance_mm + c.options.voxel_mm) << "the cradle stands off the mold";
  // And the cradle reaches up around the mold (it holds it, it is not just a plate).
  EXPECT_GT(c.support.cradle_top_z_mm, c.support.base_z_mm + c.options.base_thickness_mm + 3.0);
}

// Where a cradle holds the mold: on a 0.5 mm grid of vertical lines through the mold's footprint,
// the highest point of the cradle under the mold's lowest point, when it lies within
// clearance + 0.2 mm of the mold (distance to the mold's faces).
std::vector<char> contact_columns(const Case& c, const ColumnIndex& cradle,
                                  const ColumnIndex& mold) {
  const BoundingBox box = bounding_box(c.mold.mold_mm);
  std::vector<char> contact;
  for (double y = box.min.y() + 0.13; y < box.max.y(); y += 0.5)
    for (double x = box.min.x() + 0.13; x < box.max.x(); x += 0.5) {
      const std::vector<double> m = mold.hits_z(x, y);
      if (m.empty()) {
        contact.push_back(0);
        continue;
      }
      const double lowest = *std::min_element(m.begin(), m.end());
      double highest_below = -1e300;
      for (double z : cradle.hits_z(x, y))
        if (z < lowest) highest_below = std::max(highest_below, z);
      contact.push_back(highest_below > -1e300 &&
                        mold.distance_within({x, y, highest_below}, 1.0) <=
                            c.options.clearance_mm + 0.2);
    }
  return contact;
}

TEST(SupportGenerator, ShellHoldsTheMoldOverTheSolidCradlesContactAreaWithAFractionOfItsPlastic) {
  const Case& c = the_case();
  const ColumnIndex mold(c.mold.mold_mm, 2.0), shell(c.shell.support_mm, 2.0),
      solid(c.support.support_mm, 2.0);
  const std::vector<char> before = contact_columns(c, solid, mold),
                          after = contact_columns(c, shell, mold);
  std::size_t held_before = 0, held_both = 0;
  for (std::size_t i = 0; i < before.size(); ++i)
    held_before += before[i], held_both += before[i] && after[i];
  ::testing::Test::RecordProperty(
      "contact_kept_permille",
      static_cast<int>(1000 * held_both / std::max<std::size_t>(1, held_before)));
  EXPECT_GT(held_before, 200u) << "the solid cradle holds the urchin over at least 50 mm2";
  EXPECT_GE(held_both, 0.9 * held_before)
      << "contact columns kept by the shell, of " << held_before;
  // The mold touches the shell nowhere else: every shell vertex keeps the clearance.
  double gap = 1.0;
  for (const Eigen::Vector3d& p : c.shell.support_mm.positions)
    gap = std::min(gap, mold.distance_within(p, 1.0));
  EXPECT_GE(gap, kMeasuredClearanceFloor * c.options.clearance_mm);
  ::testing::Test::RecordProperty("shell_ml_x1000", static_cast<int>(1000 * c.shell.volume_ml));
  ::testing::Test::RecordProperty("solid_ml_x1000", static_cast<int>(1000 * c.support.volume_ml));
  EXPECT_GT(c.support.volume_ml, 0);
  EXPECT_LT(c.shell.volume_ml, 0.6 * c.support.volume_ml) << "a shell, not a block";
}

// Centre of mass of a closed mesh (divergence theorem over tetrahedra from the origin).
Eigen::Vector3d centre_of_mass(const IndexedMesh& m) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double six_v = 0;
  for (const Triangle& t : m.triangles) {
    const Eigen::Vector3d &a = m.positions[t[0]], &b = m.positions[t[1]], &c = m.positions[t[2]];
    const double w = a.dot(b.cross(c));
    six_v += w;
    sum += w * (a + b + c) / 4;
  }
  return sum / six_v;
}

// Signed distance from q to the boundary of the convex hull of pts (positive inside), 2D.
double inside_hull_margin(std::vector<Eigen::Vector2d> pts, const Eigen::Vector2d& q) {
  std::sort(pts.begin(), pts.end(), [](const auto& a, const auto& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  const auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a,
                        const Eigen::Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  std::vector<Eigen::Vector2d> hull(2 * pts.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < pts.size(); hull[k++] = pts[i++])
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
  for (std::size_t i = pts.size() - 1, t = k + 1; i-- > 0; hull[k++] = pts[i])
    while (k >= t && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
  hull.resize(k - 1);
  double margin = 1e300;
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const Eigen::Vector2d &a = hull[i], &b = hull[(i + 1) % hull.size()];
    margin = std::min(margin, cross(a, b, q) / (b - a).norm());
  }
  return margin;
}

TEST(SupportGenerator, ShellIsOnePartThatDoesNotTip) {
  const Case& c = the_case();
  const SupportResult& s = c.shell;
  const MeshCheckResult check = run_mesh_check(s.support_mm, {.find_self_intersections = false});
  EXPECT_TRUE(check.watertight);
  EXPECT_TRUE(check.manifold);
  EXPECT_TRUE(check.outward);
  EXPECT_EQ(check.components, 1u)
      << "the hollow opens to the bed; tab, rim, ribs and skin are one part";
  std::vector<Eigen::Vector2d> bed;
  for (const Triangle& t : s.support_mm.triangles) {
    bool on_bed = true;
    for (std::uint32_t v : t)
      on_bed = on_bed && std::abs(s.support_mm.positions[v].z() - s.base_z_mm) < 1e-3;
    if (on_bed)
      for (std::uint32_t v : t) bed.push_back(s.support_mm.positions[v].head<2>());
  }
  ASSERT_GT(bed.size(), 100u);
  // Mold and cradle together do not tip: their centre of mass stands well inside the bed contact.
  const BoundingBox box = bounding_box(c.mold.mold_mm);
  const Eigen::Vector3d com = centre_of_mass(c.mold.mold_mm);
  const double margin = inside_hull_margin(bed, com.head<2>());
  EXPECT_GT(margin, 0.3 * 0.5 * std::min(box.size().x(), box.size().y()))
      << "mm from the tipping edge";
}

// Distance from p along `dir` (horizontal, unit) to the first point inside `solid`, sampled every
// 0.25 mm up to `reach`; reach + 1 when there is none.
double distance_to_solid(const ColumnIndex& solid, const Eigen::Vector3d& p,
                         const Eigen::Vector3d& dir, double reach) {
  for (double d = 0.25; d <= reach; d += 0.25)
    if (solid.crossings_up(p + d * dir) % 2 == 1) return d;
  return reach + 1;
}

// Faces of the shell that face down more steeply than the overhang limit, away from the bed:
// each must be a bridge (solid just under its height on both sides, in x or in y, at most the
// default rib spacing apart) or a lip (solid beside it within the skin's thickness). Returns the
// share of such faces' area that is neither, of the sampled ones.
double unsupported_overhang_share(const Case& c, const SupportResult& s, double* sampled_mm2) {
  const SupportOptions& o = c.options;
  const ColumnIndex solid(s.support_mm, 2.0);
  const double span = SupportOptions{}.rib_spacing_mm + 2 * o.voxel_mm,
               lip = o.wall_mm + 2 * o.voxel_mm;
  const double limit = -std::cos(o.overhang_deg * M_PI / 180);
  double bad = 0, all = 0;
  for (std::size_t f = 0; f < s.support_mm.triangles.size(); f += 5) {
    const Triangle& t = s.support_mm.triangles[f];
    const Eigen::Vector3d &a = s.support_mm.positions[t[0]], &b = s.support_mm.positions[t[1]],
                          &d = s.support_mm.positions[t[2]];
    const Eigen::Vector3d n = (b - a).cross(d - a);
    const Eigen::Vector3d centre = (a + b + d) / 3;
    if (n.norm() == 0 || n.normalized().z() >= limit || centre.z() < s.base_z_mm + o.voxel_mm)
      continue;
    const Eigen::Vector3d under = centre - Eigen::Vector3d(0, 0, 0.3);
    const double reach = span;
    const double xp = distance_to_solid(solid, under, Eigen::Vector3d::UnitX(), reach);
    const double xm = distance_to_solid(solid, under, -Eigen::Vector3d::UnitX(), reach);
    const double yp = distance_to_solid(solid, under, Eigen::Vector3d::UnitY(), reach);
    const double ym = distance_to_solid(solid, under, -Eigen::Vector3d::UnitY(), reach);
    const bool bridged = xp + xm <= span || yp + ym <= span;
    const bool lipped = std::min({xp, xm, yp, ym}) <= lip;
    all += 0.5 * n.norm();
    if (!bridged && !lipped) bad += 0.5 * n.norm();
  }
  *sampled_mm2 = all;
  return bad / std::max(all, 1e-9);
}

TEST(SupportGenerator, ShellPrintsWithoutSupportMaterialItsFlatSkinBridgedBetweenRibs) {
  const Case& c = the_case();
  double sampled_mm2 = 0;
  const double share = unsupported_overhang_share(c, c.shell, &sampled_mm2);
  ::testing::Test::RecordProperty("unsupported_overhang_ppm", static_cast<int>(1e6 * share));
  EXPECT_GT(sampled_mm2, 50.0) << "the urchin's shell has skin flatter than 45 degrees";
  EXPECT_LT(share, 0.01) << "of the overhanging area is neither a bridge nor a lip";
  // Built as if the printer printed any overhang, the same skin gets no ribs, walls or pillars
  // beyond the centre lines and feet: the check sees what they do.
  SupportOptions careless = c.options;
  careless.shell = true;
  careless.overhang_deg = 89;
  const SupportResult no_ribs = run_supportgen(c.mold.mold_mm, careless);
  EXPECT_GT(unsupported_overhang_share(c, no_ribs, &sampled_mm2), 3 * share + 0.02);
}

TEST(SupportGenerator, KeepsClearOfThePourHoleAndVents) {
  const Case& c = the_case();
  ASSERT_GE(c.mold.openings.size(), 2u);
  for (const MoldOpening& o : c.mold.openings) {
    const double r = 0.5 * o.socket_outer_diameter_mm + c.options.opening_clearance_mm;
    for (const Eigen::Vector3d& p : c.support.support_mm.positions) {
      if (std::hypot(p.x() - o.cavity_point_mm.x(), p.y() - o.cavity_point_mm.y()) > r) continue;
      EXPECT_LE(p.z(), o.cavity_point_mm.z() - 0.5 * c.options.opening_clearance_mm);
    }
  }
}

TEST(SupportGenerator, EmbossesTheNameAndAnUpArrowOnBothCradles) {
  const Case& c = the_case();
  const LabelBitmap label = render_label("URCHIN");
  std::size_t pixels = 0;
  for (char p : label.pixels) pixels += p;
  EXPECT_EQ(label.width, 9 * 6 - 1) << "6 letters, 2 spaces, the arrow";
  EXPECT_GT(pixels, 60u);
  const double emboss_top =
      c.support.base_z_mm + c.options.tab_thickness_mm + c.options.label_emboss_mm;
  for (const SupportResult* s : {&c.support, &c.shell}) {
    EXPECT_GT(s->label_pixels, pixels) << "each font pixel covers several cells";
    std::size_t raised = 0;
    for (const Eigen::Vector3d& p : s->support_mm.positions)
      raised += std::abs(p.z() - emboss_top) < 1e-3;
    EXPECT_GT(raised, 50u);
  }
}

TEST(SupportGenerator, SmallCradleIsFreeOfSelfIntersections) {
  const IndexedMesh sphere = testing::make_icosphere(5, 2);
  MoldOptions mo;
  mo.voxel_mm = 0.5;
  mo.vents.directions = 100;
  const MoldResult mold = run_moldgen(sphere, testing::make_layout(sphere, {}), mo);
  SupportOptions so;
  so.openings = mold.openings;
  so.label = "S";
  so.voxel_mm = 0.6;
  const SupportResult s = run_supportgen(mold.mold_mm, so);
  const MeshCheckResult check = run_mesh_check(s.support_mm);
  EXPECT_TRUE(check.watertight);
  EXPECT_TRUE(check.manifold);
  EXPECT_EQ(check.self_intersections, 0u);
}

TEST(SupportGenerator, RejectsBadOptions) {
  SupportOptions o;
  o.clearance_mm = -1;
  EXPECT_THROW(run_supportgen(testing::make_cube(10), o), UsageError);
  EXPECT_THROW(run_supportgen(IndexedMesh{}, {}), InvalidMesh);
  SupportOptions no_wall;
  no_wall.wall_mm = 0;
  EXPECT_THROW(run_supportgen(testing::make_cube(10), no_wall), UsageError);
}

TEST(SupportSlicer, ReadsPrusaSlicerDurations) {
  EXPECT_EQ(parse_prusaslicer_duration_s("1h 2m 3s"), 3723);
  EXPECT_EQ(parse_prusaslicer_duration_s("45s"), 45);
  EXPECT_EQ(parse_prusaslicer_duration_s("1d 0h 1m 0s"), 86460);
  EXPECT_EQ(parse_prusaslicer_duration_s("soon"), -1);
  EXPECT_EQ(parse_prusaslicer_duration_s(""), -1);
}

TEST(SupportSlicer, ReadsFilamentAndGcodeSizeBackFromTheSlicedFile) {
  const testing::ScratchDir dir;
  write_mesh(testing::make_cube(20), dir / "cube.stl");
  const SliceResult s = slice_with_prusaslicer(dir / "cube.stl", dir / "cube.gcode");
  EXPECT_EQ(s.gcode_bytes, fs::file_size(dir / "cube.gcode"));
  // A 20 mm cube at the profile's 20 % infill: more than its shell (~4.6 cm3), less than solid.
  EXPECT_GT(s.filament_cm3, 3.0);
  EXPECT_LT(s.filament_cm3, 8.0);
  // 1.75 mm filament: length = volume / cross-section; weight at PLA's 1.24 g/cm3.
  EXPECT_NEAR(s.filament_mm, s.filament_cm3 * 1000 / (M_PI * 0.875 * 0.875), 0.01 * s.filament_mm);
  EXPECT_NEAR(s.filament_g, 1.24 * s.filament_cm3, 0.02 * s.filament_g);
}

TEST(SupportSlicer, AMissingSlicerIsAClearIoError) {
  SliceOptions missing;
  missing.executable = "/nonexistent/prusa-slicer";
  try {
    const testing::ScratchDir dir;
    slice_with_prusaslicer(testing::sample_path("spot.obj"), dir / "x.gcode", missing);
    ADD_FAILURE() << "missing slicer accepted";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("install the Debian package prusa-slicer"),
              std::string::npos)
        << e.what();
  }
}

TEST(SupportCommand, WritesSupportAndGcodeFromTheMoldAndItsSummary) {
  const Case& c = the_case();
  const testing::ScratchDir scratch;
  const fs::path& dir = scratch.path();
  write_mesh(c.mold.mold_mm, dir / "urchin.stl");
  MoldOptions mo;
  write_mold_summary(summarize_mold(c.mold, mo, "urchin.stl"), dir / "urchin.json");
  const std::string tool = std::string(FLEXCAST_BUILD_DIR) + "/planner/flexmold";
  const std::string log = (dir / "log").string();
  int status = std::system((tool + " supportgen " + (dir / "urchin.stl").string() + " -o " +
                            (dir / "support.stl").string() + " --gcode " +
                            (dir / "support.gcode").string() + " > " + log + " 2>&1")
                               .c_str());
  std::ifstream in(log);
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  EXPECT_EQ(WEXITSTATUS(status), 0) << text;
  EXPECT_NE(text.find("estimated print time"), std::string::npos) << text;
  EXPECT_NE(text.find("label 'URCHIN'"), std::string::npos) << text;
  // PrusaSlicer sliced it with the shipped Marlin/PLA profile and no support material.
  std::ifstream gin(dir / "support.gcode");
  const std::string gcode((std::istreambuf_iterator<char>(gin)), {});
  EXPECT_GT(gcode.size(), 100000u);
  EXPECT_NE(gcode.find("G28"), std::string::npos);
  EXPECT_NE(gcode.find("; gcode_flavor = marlin2"), std::string::npos);
  EXPECT_NE(gcode.find("; support_material = 0"), std::string::npos);
  EXPECT_NE(gcode.find("M109 S215"), std::string::npos) << "PLA first-layer temperature";
  EXPECT_NE(gcode.find("; estimated printing time (normal mode) = "), std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "support.gcode.partial"));
  status = std::system((tool + " supportgen " + (dir / "missing.stl").string() + " -o " +
                        (dir / "s.stl").string() + " > " + log + " 2>&1")
                           .c_str());
  EXPECT_EQ(WEXITSTATUS(status), 1);
}

}  // namespace
}  // namespace flexcast
