#include "planner/supportgen/support_generator.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "planner/errors.h"
#include "planner/moldgen/distance_field.h"
#include "planner/supportgen/label_bitmap.h"
#include "planner/supportgen/printable_fill.h"

namespace flexcast {
namespace {

constexpr double kEmpty = -std::numeric_limits<double>::infinity();
constexpr double kNoMold = std::numeric_limits<double>::infinity();

// A scalar grid over cells (i, j) whose centres are (i v, j v), i in [i0, i0 + nx).
struct HeightGrid {
  int i0 = 0, j0 = 0, nx = 0, ny = 0;
  std::vector<double> values;
  double& at(int i, int j) { return values[static_cast<std::size_t>((j - j0) * nx + (i - i0))]; }
  double get(int i, int j, double outside) const {
    if (i < i0 || j < j0 || i >= i0 + nx || j >= j0 + ny) return outside;
    return values[static_cast<std::size_t>((j - j0) * nx + (i - i0))];
  }
};

// What stands in a column of the cradle: a skin under the mold, or solid from the bed up (the
// rim, the label tab, a rib).
enum class Column : std::uint8_t { kNone, kSkin, kSolid };

struct Cradle {
  HeightGrid top;               // highest solid per column (kEmpty: nothing)
  std::vector<Column> columns;  // per cell of `top`
  Column& column(int i, int j) {
    return columns[static_cast<std::size_t>((j - top.j0) * top.nx + (i - top.i0))];
  }
};

void validate(const SupportOptions& o) {
  auto positive = [](double v, const char* name) {
    if (!(v > 0))
      throw UsageError(std::string(name) + " must be positive, got " + std::to_string(v));
  };
  positive(o.clearance_mm, "--clearance-mm");
  positive(o.base_thickness_mm, "base thickness");
  positive(o.rim_mm, "rim");
  positive(o.wall_mm, "--wall-mm");
  positive(o.rib_spacing_mm, "--rib-spacing-mm");
  positive(o.voxel_mm, "--voxel-mm");
  positive(o.label_pixel_mm, "label pixel");
  if (!(o.cradle_height_fraction > 0 && o.cradle_height_fraction <= 1))
    throw UsageError("--cradle-fraction must be in (0, 1], got " +
                     std::to_string(o.cradle_height_fraction));
}

// The mold's lowest z over every cell centre of `grid` (kNoMold where no face covers it).
void fill_lower_envelope(const IndexedMesh& mold, double v, HeightGrid& low) {
  low.values.assign(static_cast<std::size_t>(low.nx) * low.ny, kNoMold);
  for (const Triangle& t : mold.triangles) {
    const Eigen::Vector3d &a = mold.positions[t[0]], &b = mold.positions[t[1]],
                          &d = mold.positions[t[2]];
    const double det = (b.x() - a.x()) * (d.y() - a.y()) - (d.x() - a.x()) * (b.y() - a.y());
    if (std::abs(det) < 1e-15) continue;
    const int ia = static_cast<int>(std::ceil(std::min({a.x(), b.x(), d.x()}) / v));
    const int ib = static_cast<int>(std::floor(std::max({a.x(), b.x(), d.x()}) / v));
    const int ja = static_cast<int>(std::ceil(std::min({a.y(), b.y(), d.y()}) / v));
    const int jb = static_cast<int>(std::floor(std::max({a.y(), b.y(), d.y()}) / v));
    for (int j = ja; j <= jb; ++j)
      for (int i = ia; i <= ib; ++i) {
        const double px = i * v, py = j * v;
        const double l1 = ((px - a.x()) * (d.y() - a.y()) - (d.x() - a.x()) * (py - a.y())) / det;
        const double l2 = ((b.x() - a.x()) * (py - a.y()) - (px - a.x()) * (b.y() - a.y())) / det;
        if (l1 < -1e-12 || l2 < -1e-12 || l1 + l2 > 1 + 1e-12) continue;
        const double z = a.z() + l1 * (b.z() - a.z()) + l2 * (d.z() - a.z());
        double& cell = low.at(i, j);
        cell = std::min(cell, z);
      }
  }
}

// Cradle top: min-filter of the envelope over the clearance radius (plus a cell, so the contour
// between cell centres keeps the clearance), capped; solid rim columns within wall + clearance
// of the footprint (plus a cell, so the rim is at least a wall wide). Returns the highest top.
double shape_cradle_top(const HeightGrid& low, const SupportOptions& o, double cap, double floor_z,
                        Cradle& cradle) {
  const double v = o.voxel_mm, c = o.clearance_mm;
  cradle.top = low;
  cradle.columns.assign(low.values.size(), Column::kNone);
  const int rc = static_cast<int>(std::ceil((c + v) / v));
  // The shell's rim is at least a wall wide (a cell more than the solid cradle's).
  const int rw = o.shell ? static_cast<int>(std::ceil((o.wall_mm + c + v) / v))
                         : static_cast<int>(std::ceil((o.rim_mm + c) / v));
  double highest = kEmpty;
  for (int j = low.j0; j < low.j0 + low.ny; ++j)
    for (int i = low.i0; i < low.i0 + low.nx; ++i) {
      double lowest = kNoMold;
      bool near_mold = false;
      for (int dj = -rw; dj <= rw; ++dj)
        for (int di = -rw; di <= rw; ++di) {
          const double r2 = static_cast<double>(di * di + dj * dj);
          if (r2 > rw * rw) continue;
          const double z = low.get(i + di, j + dj, kNoMold);
          if (z == kNoMold) continue;
          near_mold = true;
          if (r2 <= rc * rc) lowest = std::min(lowest, z);
        }
      double t = kEmpty;
      if (near_mold) {
        cradle.column(i, j) = lowest == kNoMold ? Column::kSolid : Column::kSkin;
        t = std::min(cap, lowest - c);
        for (const MoldOpening& op : o.openings) {
          const double r = 0.5 * op.socket_outer_diameter_mm + o.opening_clearance_mm + v;
          if (std::hypot(i * v - op.cavity_point_mm.x(), j * v - op.cavity_point_mm.y()) <= r)
            t = std::min(t, op.cavity_point_mm.z() - o.opening_clearance_mm);
        }
        t = std::max(t, floor_z);
        highest = std::max(highest, t);
      }
      cradle.top.at(i, j) = t;
    }
  return highest;
}

// Ribs: skin columns on x and y lines every rib_spacing_mm (through the footprint's centre)
// become solid from the bed up, a wall wide.
void add_ribs(const SupportOptions& o, double cx, double cy, Cradle& cradle) {
  const double v = o.voxel_mm;
  const int spacing = std::max(2, static_cast<int>(std::lround(o.rib_spacing_mm / v)));
  const int width = std::max(1, static_cast<int>(std::lround(o.wall_mm / v)));
  const int ci = static_cast<int>(std::lround(cx / v)), cj = static_cast<int>(std::lround(cy / v));
  const auto on_rib = [&](int n) { return ((n % spacing) + spacing) % spacing < width; };
  for (int j = cradle.top.j0; j < cradle.top.j0 + cradle.top.ny; ++j)
    for (int i = cradle.top.i0; i < cradle.top.i0 + cradle.top.nx; ++i)
      if (cradle.column(i, j) == Column::kSkin && (on_rib(i - ci) || on_rib(j - cj)))
        cradle.column(i, j) = Column::kSolid;
}

// The skin's vertical thickness in column (i, j): wall_mm across the slope of the top.
double skin_depth_mm(const Cradle& cradle, int i, int j, double v, double wall_mm) {
  const HeightGrid& t = cradle.top;
  const auto slope = [&](int di, int dj) {
    const double a = t.get(i - di, j - dj, kEmpty), b = t.get(i + di, j + dj, kEmpty);
    if (a == kEmpty || b == kEmpty) return 0.0;
    return (b - a) / (2 * v);
  };
  const double gx = slope(1, 0), gy = slope(0, 1);
  return std::min(3.0, std::sqrt(1 + gx * gx + gy * gy)) * wall_mm;
}

// Layer k of the block is at z = (k0 + k) v; layer 0 lies at or under the bed.
struct ShellBlock {
  VoxelBlock voxels;
  int k0 = 0;
};

// The shell's voxels: the skin and solid columns, plus the fill that makes them printable.
ShellBlock voxelize_shell(Cradle& cradle, const SupportOptions& o, double base_z, double zmax,
                          SupportResult& result) {
  const double v = o.voxel_mm;
  const HeightGrid& t = cradle.top;
  const int k0 = static_cast<int>(std::floor(base_z / v));
  const int nz = static_cast<int>(std::ceil(zmax / v)) + 2 - k0;
  ShellBlock block{VoxelBlock(t.nx, t.ny, nz), k0};
  for (int j = t.j0; j < t.j0 + t.ny; ++j)
    for (int i = t.i0; i < t.i0 + t.nx; ++i) {
      const double top = t.get(i, j, kEmpty);
      const Column kind = cradle.column(i, j);
      if (top == kEmpty || kind == Column::kNone) continue;
      const double bottom =
          kind == Column::kSolid ? kEmpty : top - skin_depth_mm(cradle, i, j, v, o.wall_mm);
      for (int k = 0; k < nz; ++k) {
        const double z = (k0 + k) * v;
        if (z > top) break;
        if (z >= bottom) block.voxels.solid[block.voxels.index(i - t.i0, j - t.j0, k)] = 1;
      }
    }
  result.fill_voxels = add_printable_fill_in_place(block.voxels);
  // Above each top, the voxels up to a voxel higher are marked too: they are outside the solid
  // (the field there is z - top > 0), and the contour then finds the top from z - top alone.
  for (int j = t.j0; j < t.j0 + t.ny; ++j)
    for (int i = t.i0; i < t.i0 + t.nx; ++i) {
      const double top = t.get(i, j, kEmpty);
      if (top == kEmpty || cradle.column(i, j) == Column::kNone) continue;
      for (int k = std::max(0, static_cast<int>(std::floor(top / v)) - k0); k < nz; ++k) {
        const double z = (k0 + k) * v;
        if (z > top + v) break;
        if (z > top) block.voxels.solid[block.voxels.index(i - t.i0, j - t.j0, k)] = 1;
      }
    }
  return block;
}

// Label tab in front (-y) of the cradle, touching its rim, letters raised on it.
void add_label_tab(const SupportOptions& o, const BoundingBox& box, double v, double tab_top,
                   Cradle& cradle, SupportResult& result) {
  const LabelBitmap label = render_label(o.label);
  const double label_w = label.width * o.label_pixel_mm, label_h = label.height * o.label_pixel_mm;
  const double cx = 0.5 * (box.min.x() + box.max.x());
  const double rim = o.shell ? o.wall_mm : o.rim_mm;
  const double tab_y1 = box.min.y() - rim - o.clearance_mm + v, tab_y0 = tab_y1 - (label_h + 4.0);
  const double tab_x0 = cx - 0.5 * label_w - 2.0, tab_x1 = cx + 0.5 * label_w + 2.0;
  const double text_x0 = cx - 0.5 * label_w, text_y1 = 0.5 * (tab_y0 + tab_y1) + 0.5 * label_h;
  HeightGrid& top = cradle.top;
  for (int j = top.j0; j < top.j0 + top.ny; ++j)
    for (int i = top.i0; i < top.i0 + top.nx; ++i) {
      const double x = i * v, y = j * v;
      if (x < tab_x0 || x > tab_x1 || y < tab_y0 || y > tab_y1) continue;
      const int px = static_cast<int>(std::floor((x - text_x0) / o.label_pixel_mm));
      const int py = static_cast<int>(std::floor((text_y1 - y) / o.label_pixel_mm));
      const bool raised = label.at(px, py);
      result.label_pixels += raised;
      double& t = top.at(i, j);
      t = std::max(t, tab_top + (raised ? o.label_emboss_mm : 0.0));
      cradle.column(i, j) = Column::kSolid;
    }
}

}  // namespace

SupportResult run_supportgen(const IndexedMesh& mold, const SupportOptions& o) {
  validate(o);
  if (mold.triangles.empty()) throw InvalidMesh("supportgen: the mold mesh has no faces");
  const double v = o.voxel_mm;
  const BoundingBox box = bounding_box(mold);
  SupportResult result;
  result.base_z_mm = box.min.z() - o.clearance_mm - o.base_thickness_mm;
  const double cap = box.min.z() + o.cradle_height_fraction * (box.max.z() - box.min.z());
  const LabelBitmap label = render_label(o.label);
  const double label_w = label.width * o.label_pixel_mm, label_h = label.height * o.label_pixel_mm;
  const double margin =
      o.shell ? o.wall_mm + o.clearance_mm + 3 * v : o.rim_mm + o.clearance_mm + 2 * v;
  const double cx = 0.5 * (box.min.x() + box.max.x()), cy = 0.5 * (box.min.y() + box.max.y());
  const double xmin = std::min(box.min.x() - margin, cx - 0.5 * label_w - 2.0 - 2 * v);
  const double xmax = std::max(box.max.x() + margin, cx + 0.5 * label_w + 2.0 + 2 * v);

  HeightGrid low;  // the mold's lower envelope per column (+inf where no mold)
  low.i0 = static_cast<int>(std::floor(xmin / v));
  low.j0 = static_cast<int>(std::floor((box.min.y() - margin - label_h - 4.0) / v));
  low.nx = static_cast<int>(std::ceil(xmax / v)) - low.i0 + 1;
  low.ny = static_cast<int>(std::ceil((box.max.y() + margin) / v)) - low.j0 + 1;
  fill_lower_envelope(mold, v, low);

  Cradle cradle;
  const double highest =
      shape_cradle_top(low, o, cap, result.base_z_mm + o.base_thickness_mm, cradle);
  if (highest == kEmpty)
    throw InvalidMesh("supportgen: the mold has no footprint (is it a closed mesh?)");
  result.cradle_top_z_mm = highest;
  if (o.shell) add_ribs(o, cx, cy, cradle);
  const double tab_top = result.base_z_mm + o.tab_thickness_mm;
  add_label_tab(o, box, v, tab_top, cradle, result);

  const double zmax = std::max(result.cradle_top_z_mm, tab_top + o.label_emboss_mm);
  const HeightGrid& top = cradle.top;
  const Box3 field_box{
      Eigen::Vector3d(top.i0 * v, top.j0 * v, result.base_z_mm - 2 * v),
      Eigen::Vector3d((top.i0 + top.nx - 1) * v, (top.j0 + top.ny - 1) * v, zmax + 2 * v)};
  const double base_z = result.base_z_mm;
  const PointField solid_field = [&](const Eigen::Vector3d& p) -> float {
    const int i = static_cast<int>(std::lround(p.x() / v)),
              j = static_cast<int>(std::lround(p.y() / v));
    const double t = top.get(i, j, kEmpty);
    if (t == kEmpty) return static_cast<float>(v);
    return static_cast<float>(std::max(base_z - p.z(), p.z() - t));
  };
  if (!o.shell) {
    result.support_mm = contour_box_field(field_box, v, solid_field);
    result.volume_ml = signed_volume_ml(result.support_mm);
    return result;
  }
  const ShellBlock block = voxelize_shell(cradle, o, result.base_z_mm, zmax, result);
  const PointField field = [&](const Eigen::Vector3d& p) -> float {
    const int i = static_cast<int>(std::lround(p.x() / v)),
              j = static_cast<int>(std::lround(p.y() / v));
    const double t = top.get(i, j, kEmpty);
    if (t == kEmpty) return static_cast<float>(v);
    const int k = static_cast<int>(std::lround(p.z() / v)) - block.k0;
    // ±v: the voxels decide only where the bed and the top (base - z, z - t, both within a
    // voxel of 0 next to their crossings) do not, so those stay exact planes and heights.
    const double occupied = block.voxels.at(i - top.i0, j - top.j0, k) ? -v : v;
    return static_cast<float>(std::max({base_z - p.z(), p.z() - t, occupied}));
  };
  result.support_mm = contour_box_field(field_box, v, field);
  result.volume_ml = signed_volume_ml(result.support_mm);
  return result;
}

}  // namespace flexcast
