#include "support/support_generator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>

#include "check/mesh_check.h"
#include "errors.h"
#include "helpers/test_meshes.h"
#include "io/mesh_writer.h"
#include "mold/mold_summary.h"
#include "mold/mold_test_support.h"
#include "support/label_bitmap.h"
#include "support/prusa_slicer.h"
#include "helpers/scratch_dir.h"

namespace flexcast {
namespace {

namespace fs = std::filesystem;

// The sea urchin's mold: arms up and down, several vents.
struct Case {
  MoldResult mold;
  SupportOptions options;
  SupportResult support;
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
double point_triangle_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                               const Eigen::Vector3d& c) {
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
          best = std::min(best, point_triangle_distance(p, mesh_.positions[t[0]], mesh_.positions[t[1]],
                                                        mesh_.positions[t[2]]));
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
    } else if (zmax < s.base_z_mm + the_case().options.voxel_mm && n.normalized().z() < -std::cos(M_PI / 4)) {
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
  for (const Eigen::Vector3d& p : c.support.support_mm.positions) ASSERT_EQ(mold.crossings_up(p) % 2, 0);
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

TEST(SupportGenerator, EmbossesTheNameAndAnUpArrow) {
  const Case& c = the_case();
  const LabelBitmap label = render_label("URCHIN");
  std::size_t pixels = 0;
  for (char p : label.pixels) pixels += p;
  EXPECT_EQ(label.width, 9 * 6 - 1) << "6 letters, 2 spaces, the arrow";
  EXPECT_GT(pixels, 60u);
  EXPECT_GT(c.support.label_pixels, pixels) << "each font pixel covers several cells";
  const double emboss_top = c.support.base_z_mm + c.options.tab_thickness_mm + c.options.label_emboss_mm;
  std::size_t raised = 0;
  for (const Eigen::Vector3d& p : c.support.support_mm.positions) raised += std::abs(p.z() - emboss_top) < 1e-3;
  EXPECT_GT(raised, 50u);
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
}

TEST(SupportSlicer, ReadsPrusaSlicerDurations) {
  EXPECT_EQ(parse_prusaslicer_duration_s("1h 2m 3s"), 3723);
  EXPECT_EQ(parse_prusaslicer_duration_s("45s"), 45);
  EXPECT_EQ(parse_prusaslicer_duration_s("1d 0h 1m 0s"), 86460);
  EXPECT_EQ(parse_prusaslicer_duration_s("soon"), -1);
  EXPECT_EQ(parse_prusaslicer_duration_s(""), -1);
}

TEST(SupportSlicer, AMissingSlicerIsAClearIoError) {
  SliceOptions missing;
  missing.executable = "/nonexistent/prusa-slicer";
  try {
    const testing::ScratchDir dir;
    slice_with_prusaslicer(testing::sample_path("spot.obj"), dir / "x.gcode", missing);
    ADD_FAILURE() << "missing slicer accepted";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("install the Debian package prusa-slicer"), std::string::npos) << e.what();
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
                            (dir / "support.stl").string() + " --gcode " + (dir / "support.gcode").string() +
                            " > " + log + " 2>&1")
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
