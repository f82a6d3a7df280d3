#include "planner/supportgen/support_generator.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "planner/errors.h"
#include "planner/moldgen/distance_field.h"
#include "planner/supportgen/label_bitmap.h"

namespace flexcast {
namespace {

constexpr double kEmpty = -std::numeric_limits<double>::infinity();
constexpr double kNoMold = std::numeric_limits<double>::infinity();

// A scalar grid over cells (i, j) whose centres are (i v, j v), i in [i0, i0 + nx). The contour
// samples its field at exactly these centres, so a value per cell is a value per sample column.
struct HeightGrid {
  int i0 = 0, j0 = 0, nx = 0, ny = 0;
  std::vector<double> values;
  bool inside(int i, int j) const { return i >= i0 && j >= j0 && i < i0 + nx && j < j0 + ny; }
  std::size_t index(int i, int j) const {
    return static_cast<std::size_t>((j - j0) * nx + (i - i0));
  }
  double& at(int i, int j) { return values[index(i, j)]; }
  double get(int i, int j, double outside) const {
    return inside(i, j) ? values[index(i, j)] : outside;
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
  positive(o.rib_mm, "--rib-mm");
  positive(o.rib_spacing_mm, "--rib-spacing-mm");
  positive(o.voxel_mm, "--voxel-mm");
  positive(o.label_pixel_mm, "label pixel");
  if (!(o.overhang_deg > 0 && o.overhang_deg < 90))
    throw UsageError("overhang_deg must be in (0, 90), got " + std::to_string(o.overhang_deg));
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

// Highest the cradle may reach in column (i, j) because of the pour hole and vents:
// opening_clearance_mm under any of them whose socket is near in plan; kNoMold where none is.
double opening_limit(const SupportOptions& o, int i, int j) {
  const double v = o.voxel_mm;
  double t = kNoMold;
  for (const MoldOpening& op : o.openings) {
    const double r = 0.5 * op.socket_outer_diameter_mm + o.opening_clearance_mm + v;
    if (std::hypot(i * v - op.cavity_point_mm.x(), j * v - op.cavity_point_mm.y()) <= r)
      t = std::min(t, op.cavity_point_mm.z() - o.opening_clearance_mm);
  }
  return t;
}

// Highest the cradle may reach in column (i, j) under the mold: clearance_mm under the mold's
// lowest point within the clearance radius (plus a cell, so the contour between cell centres
// keeps the clearance), under the openings, never under floor_z; kNoMold where no mold is near.
double clearance_top(const HeightGrid& low, const SupportOptions& o, int i, int j, double floor_z) {
  const double v = o.voxel_mm, c = o.clearance_mm;
  const int rc = static_cast<int>(std::ceil((c + v) / v));
  double lowest = kNoMold;
  for (int dj = -rc; dj <= rc; ++dj)
    for (int di = -rc; di <= rc; ++di)
      if (di * di + dj * dj <= rc * rc) lowest = std::min(lowest, low.get(i + di, j + dj, kNoMold));
  if (lowest == kNoMold) return kNoMold;
  return std::max(std::min(lowest - c, opening_limit(o, i, j)), floor_z);
}

// Where the label tab goes and what it shows.
struct LabelTab {
  LabelBitmap label;
  double x0 = 0, x1 = 0, y0 = 0, y1 = 0;  // the tab, mm
  double text_x0 = 0, text_y1 = 0;        // the text's top-left corner, mm
  double top_z = 0;                       // the tab's top (letters stand on it)
};

// A tab in front (-y) of the mold reaching back to `back_y`, the text centred in its front part,
// which starts `front_y` (or back_y, if that is further front) less the text's height and 4 mm.
LabelTab place_label_tab(const SupportOptions& o, double cx, double front_y, double back_y,
                         double base_z) {
  LabelTab tab;
  tab.label = render_label(o.label);
  const double label_w = tab.label.width * o.label_pixel_mm;
  const double label_h = tab.label.height * o.label_pixel_mm;
  tab.y1 = back_y;
  tab.y0 = std::min(front_y, back_y) - (label_h + 4.0);
  tab.x0 = cx - 0.5 * label_w - 2.0, tab.x1 = cx + 0.5 * label_w + 2.0;
  tab.text_x0 = cx - 0.5 * label_w;
  tab.text_y1 = tab.y0 + 0.5 * (label_h + 4.0) + 0.5 * label_h;
  tab.top_z = base_z + o.tab_thickness_mm;
  return tab;
}

// The tab's top at (x, y) (letters raised), kEmpty off the tab; counts raised cells.
double tab_top_at(const LabelTab& tab, const SupportOptions& o, double x, double y,
                  std::size_t* raised_cells) {
  if (x < tab.x0 || x > tab.x1 || y < tab.y0 || y > tab.y1) return kEmpty;
  const int px = static_cast<int>(std::floor((x - tab.text_x0) / o.label_pixel_mm));
  const int py = static_cast<int>(std::floor((tab.text_y1 - y) / o.label_pixel_mm));
  const bool raised = tab.label.at(px, py);
  if (raised_cells) *raised_cells += raised;
  return tab.top_z + (raised ? o.label_emboss_mm : 0.0);
}

// The solid cradle's top: the clearance top capped, a rim_mm rim (at the cap) around the
// footprint, and the label tab touching the rim in front. Returns the highest top of the cradle.
double shape_solid_top(const HeightGrid& low, const SupportOptions& o, double cap,
                       const BoundingBox& box, SupportResult& result, HeightGrid& top) {
  const double v = o.voxel_mm, floor_z = result.base_z_mm + o.base_thickness_mm;
  top = low;
  const int rw = static_cast<int>(std::ceil((o.rim_mm + o.clearance_mm) / v));
  double highest = kEmpty;
  for (int j = low.j0; j < low.j0 + low.ny; ++j)
    for (int i = low.i0; i < low.i0 + low.nx; ++i) {
      bool near_mold = false;
      for (int dj = -rw; dj <= rw && !near_mold; ++dj)
        for (int di = -rw; di <= rw && !near_mold; ++di)
          near_mold = di * di + dj * dj <= rw * rw && low.get(i + di, j + dj, kNoMold) != kNoMold;
      double t = kEmpty;
      if (near_mold) {
        const double clear = clearance_top(low, o, i, j, floor_z);
        t = std::max(std::min({cap, clear, opening_limit(o, i, j)}), floor_z);
        highest = std::max(highest, t);
      }
      top.at(i, j) = t;
    }
  const double cx = 0.5 * (box.min.x() + box.max.x());
  const double rim_front = box.min.y() - o.rim_mm - o.clearance_mm + v;
  const LabelTab tab = place_label_tab(o, cx, rim_front, rim_front, result.base_z_mm);
  for (int j = top.j0; j < top.j0 + top.ny; ++j)
    for (int i = top.i0; i < top.i0 + top.nx; ++i)
      top.at(i, j) = std::max(top.at(i, j), tab_top_at(tab, o, i * v, j * v, &result.label_pixels));
  return highest;
}

// The solid cradle: the capped clearance top from the bed up, with its rim and label tab.
void build_solid_cradle(const HeightGrid& low, const SupportOptions& o, const BoundingBox& box,
                        double cap, SupportResult& result) {
  const double v = o.voxel_mm;
  HeightGrid top;
  result.cradle_top_z_mm = shape_solid_top(low, o, cap, box, result, top);
  if (result.cradle_top_z_mm == kEmpty)
    throw InvalidMesh("supportgen: the mold has no footprint (is it a closed mesh?)");
  const double zmax =
      std::max(result.cradle_top_z_mm, result.base_z_mm + o.tab_thickness_mm + o.label_emboss_mm);
  const Box3 field_box{
      Eigen::Vector3d(top.i0 * v, top.j0 * v, result.base_z_mm - 2 * v),
      Eigen::Vector3d((top.i0 + top.nx - 1) * v, (top.j0 + top.ny - 1) * v, zmax + 2 * v)};
  const double base_z = result.base_z_mm;
  result.support_mm = contour_box_field(field_box, v, [&](const Eigen::Vector3d& p) -> float {
    const double t = top.get(static_cast<int>(std::lround(p.x() / v)),
                             static_cast<int>(std::lround(p.y() / v)), kEmpty);
    if (t == kEmpty) return static_cast<float>(v);
    return static_cast<float>(std::max(base_z - p.z(), p.z() - t));
  });
}

// The shell on the cells of the mold's envelope grid.
struct Shell {
  HeightGrid clear;  // clearance top per cell (kNoMold: no mold near)
  HeightGrid top;    // top of the cell's column (kEmpty: no column)
  HeightGrid under;  // underside of the skin; the bed where the column stands on it
  std::vector<std::uint8_t> rib_x, rib_y;  // 1: the cell's column carries a rib on its x / y line
  std::vector<std::uint8_t> pillar;        // 1: solid from the bed (an edge wall, a pillar)
  HeightGrid foot;  // top of a foot on the bed beyond the skin (kEmpty: none)
  double bed_z = 0;
  bool has_column(int i, int j) const { return top.get(i, j, kEmpty) != kEmpty; }
  // Solid from the bed to the top: a rib, a pillar, or a skin resting on the bed.
  bool grounded(std::size_t q) const {
    return rib_x[q] || rib_y[q] || pillar[q] || under.values[q] <= bed_z;
  }
};

// Bottom of a skin wall_mm thick under the clearance top of cell (i, j), measured along the
// surface's normal: the top eroded by a ball of radius wall_mm (the lowest point of the spheres'
// undersides over the cells within wall_mm), so steep and flat skin are alike across.
double eroded_top(const HeightGrid& clear, double v, double wall_mm, int i, int j) {
  const int r = static_cast<int>(std::floor(wall_mm / v));
  double e = clear.get(i, j, kNoMold) - wall_mm;
  for (int dj = -r; dj <= r; ++dj)
    for (int di = -r; di <= r; ++di) {
      const double d2 = v * v * (di * di + dj * dj);
      const double t = clear.get(i + di, j + dj, kNoMold);
      if (d2 <= wall_mm * wall_mm && t != kNoMold)
        e = std::min(e, t - std::sqrt(wall_mm * wall_mm - d2));
    }
  return e;
}

// Skin columns: wall_mm under the clearance top, wherever that lies under the cap (the skin
// stops at the cradle height); within a voxel of the bed a column stands on it.
void shape_skin(const HeightGrid& low, const SupportOptions& o, double cap, Shell& s) {
  const double v = o.voxel_mm, floor_z = s.bed_z + o.base_thickness_mm;
  s.clear = s.top = s.under = low;
  for (int j = low.j0; j < low.j0 + low.ny; ++j)
    for (int i = low.i0; i < low.i0 + low.nx; ++i)
      s.clear.at(i, j) = clearance_top(low, o, i, j, floor_z);
  for (int j = low.j0; j < low.j0 + low.ny; ++j)
    for (int i = low.i0; i < low.i0 + low.nx; ++i) {
      const double t = s.clear.at(i, j);
      const double u = t == kNoMold ? kNoMold : eroded_top(s.clear, v, o.wall_mm, i, j);
      s.top.at(i, j) = u < cap ? std::min(t, cap) : kEmpty;
      s.under.at(i, j) = u < s.bed_z + v ? s.bed_z : u;
    }
  const std::size_t n = low.values.size();
  s.rib_x.assign(n, 0), s.rib_y.assign(n, 0), s.pillar.assign(n, 0);
}

// True if the skin's underside at (i, j) is flatter than the slicer prints without support:
// its slope under tan(90° - overhang_deg) (central differences, one-sided at the skin's edge).
bool flat_underside(const Shell& s, double v, double rise, int i, int j) {
  const auto slope = [&](int di, int dj) {
    const bool a = s.has_column(i - di, j - dj), b = s.has_column(i + di, j + dj);
    if (!a && !b) return 0.0;
    const double lo = s.under.get(a ? i - di : i, a ? j - dj : j, 0);
    const double hi = s.under.get(b ? i + di : i, b ? j + dj : j, 0);
    return (hi - lo) / ((a && b ? 2 : 1) * v);
  };
  return std::hypot(slope(1, 0), slope(0, 1)) < rise;
}

// Skin that needs a rib under it: flat (flat_underside), off the bed, and farther than wall_mm
// from steeper skin lower than it. Nearer, it is a lip on the skin below, overhanging by no more
// than the skin is thick, which the slicer's overhang perimeters print; farther (the bottom of a
// bowl, a plateau), it is a bridge and needs anchors.
std::vector<std::uint8_t> cells_needing_ribs(const SupportOptions& o, const Shell& s) {
  const HeightGrid& g = s.top;
  const double v = o.voxel_mm, rise = std::tan((90 - o.overhang_deg) * M_PI / 180);
  std::vector<std::uint8_t> flat(g.values.size(), 0), needs(g.values.size(), 0);
  for (int j = g.j0; j < g.j0 + g.ny; ++j)
    for (int i = g.i0; i < g.i0 + g.nx; ++i)
      flat[g.index(i, j)] = s.has_column(i, j) && flat_underside(s, v, rise, i, j);
  const int reach = static_cast<int>(std::floor(o.wall_mm / v));
  for (int j = g.j0; j < g.j0 + g.ny; ++j)
    for (int i = g.i0; i < g.i0 + g.nx; ++i) {
      const std::size_t q = g.index(i, j);
      if (!flat[q] || s.under.values[q] <= s.bed_z) continue;
      bool lip = false;
      for (int dj = -reach; dj <= reach && !lip; ++dj)
        for (int di = -reach; di <= reach && !lip; ++di) {
          if (di * di + dj * dj > reach * reach || !s.has_column(i + di, j + dj)) continue;
          const std::size_t r = g.index(i + di, j + dj);
          lip = !flat[r] && s.under.values[r] < s.under.values[q] - rise * v;
        }
      needs[q] = !lip;
    }
  return needs;
}

// Feet: where a rib line leaves the skin's outline, a post of 3 × 3 cells stands on the bed up to
// the skin, so the bed contact spans the whole cradle however little of it needs ribs (a base
// that does not tip).
void add_feet(int spacing, int ci, int cj, Shell& s) {
  const auto on_line = [&](int n) { return ((n % spacing) + spacing) % spacing == 0; };
  std::vector<std::size_t> feet;
  for (int j = s.top.j0; j < s.top.j0 + s.top.ny; ++j)
    for (int i = s.top.i0; i < s.top.i0 + s.top.nx; ++i) {
      if (!s.has_column(i, j) || (!on_line(i - ci) && !on_line(j - cj))) continue;
      const bool outline = !s.has_column(i + 1, j) || !s.has_column(i - 1, j) ||
                           !s.has_column(i, j + 1) || !s.has_column(i, j - 1);
      if (outline) feet.push_back(s.top.index(i, j));
    }
  for (std::size_t q : feet) {
    const int i = s.top.i0 + static_cast<int>(q % s.top.nx);
    const int j = s.top.j0 + static_cast<int>(q / s.top.nx);
    for (int dj = -1; dj <= 1; ++dj)
      for (int di = -1; di <= 1; ++di)
        if (s.has_column(i + di, j + dj)) s.pillar[s.top.index(i + di, j + dj)] = 1;
  }
}

// Cells of the mold's footprint widened by rim_mm + clearance_mm (where the solid cradle stands).
std::vector<std::uint8_t> widened_footprint(const HeightGrid& low, const SupportOptions& o) {
  const int rw = static_cast<int>(std::ceil((o.rim_mm + o.clearance_mm) / o.voxel_mm));
  std::vector<std::uint8_t> near(low.values.size(), 0);
  for (int j = low.j0; j < low.j0 + low.ny; ++j)
    for (int i = low.i0; i < low.i0 + low.nx; ++i) {
      if (low.get(i, j, kNoMold) == kNoMold) continue;
      for (int dj = -rw; dj <= rw; ++dj)
        for (int di = -rw; di <= rw; ++di)
          if (di * di + dj * dj <= rw * rw && low.inside(i + di, j + dj))
            near[low.index(i + di, j + dj)] = 1;
    }
  return near;
}

// Feet on the bed, tab_thickness_mm high and 3 cells wide, along the rib lines from the skin's
// outline out to the edge of the widened footprint: the bed contact spans the mold's whole
// footprint, as the solid cradle's does, where the skin covers only the part under the cap.
void add_feet_beyond_the_skin(const HeightGrid& low, const SupportOptions& o, int spacing, int ci,
                              int cj, Shell& s) {
  const std::vector<std::uint8_t> near = widened_footprint(low, o);
  s.foot = s.top;
  std::fill(s.foot.values.begin(), s.foot.values.end(), kEmpty);
  const double top = s.bed_z + o.tab_thickness_mm;
  const auto walk = [&](int i, int j, int di, int dj) {  // from skin outward along a line
    for (bool from_skin = false; s.top.inside(i, j); i += di, j += dj) {
      const std::size_t q = s.top.index(i, j);
      if (s.has_column(i, j)) {
        from_skin = true;
        continue;
      }
      if (!from_skin || !near[q]) {
        from_skin = false;
        continue;
      }
      for (int w = -1; w <= 1; ++w)
        if (s.top.inside(i + w * dj, j + w * di) && !s.has_column(i + w * dj, j + w * di))
          s.foot.at(i + w * dj, j + w * di) = std::min(top, s.clear.at(i + w * dj, j + w * di));
    }
  };
  const auto on_line = [&](int n) { return ((n % spacing) + spacing) % spacing == 0; };
  for (int i = s.top.i0; i < s.top.i0 + s.top.nx; ++i)
    if (on_line(i - ci)) walk(i, s.top.j0, 0, 1), walk(i, s.top.j0 + s.top.ny - 1, 0, -1);
  for (int j = s.top.j0; j < s.top.j0 + s.top.ny; ++j)
    if (on_line(j - cj)) walk(s.top.i0, j, 1, 0), walk(s.top.i0 + s.top.nx - 1, j, -1, 0);
}

// Ribs rib_mm thick on x and y lines every rib_spacing_mm through (cx, cy), from the bed up to
// the skin, under the skin that needs them: it is a bridge between ribs at most the rib spacing
// apart (anchor_bridges closes what the lines leave open), and steeper skin grows from it layer
// by layer. The two lines through the centre run under all the skin, from edge to
// edge of the outline: with the rest they are the base that does not tip.
void add_ribs(const SupportOptions& o, const std::vector<std::uint8_t>& needs, double cx, double cy,
              Shell& s) {
  const double v = o.voxel_mm;
  const int spacing = std::max(2, static_cast<int>(std::lround(o.rib_spacing_mm / v)));
  const int ci = static_cast<int>(std::lround(cx / v));
  const int cj = static_cast<int>(std::lround(cy / v));
  const auto on_line = [&](int n) { return ((n % spacing) + spacing) % spacing == 0; };
  for (int j = s.top.j0; j < s.top.j0 + s.top.ny; ++j)
    for (int i = s.top.i0; i < s.top.i0 + s.top.nx; ++i) {
      const std::size_t q = s.top.index(i, j);
      if (!s.has_column(i, j) || s.under.values[q] <= s.bed_z) continue;
      s.rib_x[q] = i == ci || (needs[q] && on_line(i - ci));
      s.rib_y[q] = j == cj || (needs[q] && on_line(j - cj));
      const bool outline = !s.has_column(i + 1, j) || !s.has_column(i - 1, j) ||
                           !s.has_column(i, j + 1) || !s.has_column(i, j - 1);
      s.pillar[q] = needs[q] && outline;
    }
  add_feet(spacing, ci, cj, s);
}

// True if column r holds solid at height z: a rib, pillar or skin resting on the bed that
// reaches it, or skin spanning it.
bool solid_at(const Shell& s, std::size_t r, double z) {
  if (s.top.values[r] == kEmpty || s.top.values[r] < z) return false;
  return s.grounded(r) || s.under.values[r] <= z;
}

// The cell where a walk from (i, j) along (di, dj) meets solid at height z within `reach` cells
// (its distance in cells), or, when there is none, the last cell of the skin it crossed before
// leaving it or rising above `level` (as a negative distance, -1 when it left at once).
int walk_to_anchor(const Shell& s, int i, int j, int di, int dj, int reach, double z, double level,
                   std::size_t* edge) {
  int last = -1;
  for (int n = 1; n <= reach; ++n) {
    const int a = i + n * di, b = j + n * dj;
    if (!s.top.inside(a, b)) break;
    const std::size_t r = s.top.index(a, b);
    if (solid_at(s, r, z)) return n;
    if (last == n - 1 && s.has_column(a, b) && s.under.values[r] <= level) {
      *edge = r;
      last = n;
    }
  }
  return -1 - std::max(last, 0);
}

// Skin that needs ribs must be a bridge between two anchors at most rib_spacing_mm apart, in x
// or in y. Where the rib lines leave a cell of it anchored on one side only (a patch smaller than
// the spacing, a free edge between lines), the skin's last cell toward the missing side stands on
// the bed: a short wall for the bridge to end on. Returns the walls added.
std::size_t anchor_bridges(const SupportOptions& o, const std::vector<std::uint8_t>& needs,
                           Shell& s) {
  const int reach = static_cast<int>(std::floor(o.rib_spacing_mm / o.voxel_mm));
  std::size_t walls = 0;
  for (int j = s.top.j0; j < s.top.j0 + s.top.ny; ++j)
    for (int i = s.top.i0; i < s.top.i0 + s.top.nx; ++i) {
      const std::size_t q = s.top.index(i, j);
      if (!needs[q] || s.grounded(q)) continue;
      // Anchors hold solid a voxel under the skin's bottom; the skin ends where it rises above it.
      const double z = s.under.values[q] - o.voxel_mm, level = s.under.values[q] + o.voxel_mm;
      std::size_t edge[4] = {q, q, q, q};
      const int d[4] = {walk_to_anchor(s, i, j, 1, 0, reach, z, level, &edge[0]),
                        walk_to_anchor(s, i, j, -1, 0, reach, z, level, &edge[1]),
                        walk_to_anchor(s, i, j, 0, 1, reach, z, level, &edge[2]),
                        walk_to_anchor(s, i, j, 0, -1, reach, z, level, &edge[3])};
      const bool x_ok = d[0] > 0 && d[1] > 0 && d[0] + d[1] <= reach;
      const bool y_ok = d[2] > 0 && d[3] > 0 && d[2] + d[3] <= reach;
      if (x_ok || y_ok) continue;
      // Close the axis whose free ends are nearer.
      const int axis = std::abs(d[0]) + std::abs(d[1]) <= std::abs(d[2]) + std::abs(d[3]) ? 0 : 2;
      for (int k = axis; k < axis + 2; ++k)
        if (d[k] < 0) s.pillar[edge[k]] = 1, ++walls;
    }
  return walls;
}

// Cells of the 4-connected set of `mask` cells that holds `seed`, marked with `label` in `part`.
std::vector<std::size_t> island_of(const HeightGrid& g, const std::vector<std::uint8_t>& mask,
                                   std::size_t seed, int label, std::vector<int>& part) {
  std::vector<std::size_t> cells{seed};
  part[seed] = label;
  for (std::size_t k = 0; k < cells.size(); ++k) {
    const int i = g.i0 + static_cast<int>(cells[k] % g.nx);
    const int j = g.j0 + static_cast<int>(cells[k] / g.nx);
    const int di[4] = {1, -1, 0, 0}, dj[4] = {0, 0, 1, -1};
    for (int n = 0; n < 4; ++n) {
      if (!g.inside(i + di[n], j + dj[n])) continue;
      const std::size_t r = g.index(i + di[n], j + dj[n]);
      if (mask[r] && part[r] < 0) part[r] = label, cells.push_back(r);
    }
  }
  return cells;
}

// The cell of `cells` nearest their centroid.
std::size_t central_cell(const HeightGrid& g, const std::vector<std::size_t>& cells) {
  double si = 0, sj = 0;
  for (std::size_t q : cells) si += q % g.nx, sj += q / g.nx;
  si /= cells.size(), sj /= cells.size();
  const auto off = [&](std::size_t q) { return std::hypot(q % g.nx - si, q / g.nx - sj); };
  return *std::min_element(cells.begin(), cells.end(),
                           [&](std::size_t a, std::size_t b) { return off(a) < off(b); });
}

// Each island of `mask` (skin that needs a rib, or any skin) that nothing grounds (no
// rib crosses it, no part rests on the bed) would start printing in the air: a pillar of 3 × 3
// cells from the bed to the top, at the island's cell nearest its centre, ties it down.
// Returns the pillars added.
std::size_t add_pillars_under_islands(const std::vector<std::uint8_t>& mask, Shell& s) {
  const HeightGrid& g = s.top;
  std::vector<int> part(g.values.size(), -1);
  std::size_t pillars = 0;
  for (std::size_t seed = 0; seed < part.size(); ++seed) {
    if (part[seed] >= 0 || !mask[seed]) continue;
    const std::vector<std::size_t> cells = island_of(g, mask, seed, static_cast<int>(seed), part);
    if (std::any_of(cells.begin(), cells.end(), [&](std::size_t q) { return s.grounded(q); }))
      continue;
    const std::size_t centre = central_cell(g, cells);
    const int ci = g.i0 + static_cast<int>(centre % g.nx);
    const int cj = g.j0 + static_cast<int>(centre / g.nx);
    for (int dj = -1; dj <= 1; ++dj)
      for (int di = -1; di <= 1; ++di)
        if (g.inside(ci + di, cj + dj) && part[g.index(ci + di, cj + dj)] == part[centre])
          s.pillar[g.index(ci + di, cj + dj)] = 1;
    ++pillars;
  }
  return pillars;
}

// The front (least y) of the grounded columns across the label tab's width (of any column when
// none is there): the tab reaches back to it, so it joins what stands on the bed.
double grounded_front_y(const SupportOptions& o, double cx, const Shell& s) {
  const double v = o.voxel_mm;
  const double half_w = 0.5 * render_label(o.label).width * o.label_pixel_mm + 2.0;
  double grounded = kNoMold, any = kNoMold;
  for (int j = s.top.j0; j < s.top.j0 + s.top.ny; ++j)
    for (int i = s.top.i0; i < s.top.i0 + s.top.nx; ++i) {
      if (!s.has_column(i, j)) continue;
      any = std::min(any, j * v);
      if (std::abs(i * v - cx) <= half_w && s.grounded(s.top.index(i, j)))
        grounded = std::min(grounded, j * v);
    }
  return grounded == kNoMold ? any : grounded;
}

// The shell's solid as a field (negative inside) at a sample point of the grid.
struct ShellField {
  const SupportOptions& o;
  const Shell& s;
  const LabelTab& tab;
  float operator()(const Eigen::Vector3d& p) const {
    const double v = o.voxel_mm;
    const int i = static_cast<int>(std::lround(p.x() / v));
    const int j = static_cast<int>(std::lround(p.y() / v));
    const double bed = s.bed_z - p.z();
    double f = v;
    // The tab's back may reach under the mold: there it stays the clearance under it.
    const double tab_top =
        std::min(tab_top_at(tab, o, p.x(), p.y(), nullptr), s.clear.get(i, j, kNoMold));
    if (tab_top != kEmpty) f = std::max(bed, p.z() - tab_top);
    const double foot = s.foot.get(i, j, kEmpty);
    if (foot != kEmpty) f = std::min(f, std::max(bed, p.z() - foot));
    if (s.has_column(i, j)) {
      const std::size_t q = s.top.index(i, j);
      const double top = s.top.values[q];
      const double under = s.pillar[q] ? s.bed_z : s.under.values[q];
      f = std::min(f, std::max({bed, p.z() - top, under - p.z()}));
    }
    return static_cast<float>(std::min(f, rib_field(p, i, j)));
  }
  // Ribs rib_mm thick centred on the rib lines through the cells near (i, j), each from the bed
  // to its line cell's top.
  double rib_field(const Eigen::Vector3d& p, int i, int j) const {
    const double v = o.voxel_mm;
    const int reach = static_cast<int>(std::ceil(0.5 * o.rib_mm / v));
    double f = v;
    for (int d = -reach; d <= reach; ++d) {
      if (s.top.inside(i + d, j) && s.rib_x[s.top.index(i + d, j)])
        f = std::min(f, rib_slab(p.x() - (i + d) * v, p.z(), s.top.index(i + d, j)));
      if (s.top.inside(i, j + d) && s.rib_y[s.top.index(i, j + d)])
        f = std::min(f, rib_slab(p.y() - (j + d) * v, p.z(), s.top.index(i, j + d)));
    }
    return f;
  }
  double rib_slab(double offset_mm, double z, std::size_t cell) const {
    return std::max({std::abs(offset_mm) - 0.5 * o.rib_mm, s.bed_z - z, z - s.top.values[cell]});
  }
};

void build_shell_cradle(const HeightGrid& low, const SupportOptions& o, const BoundingBox& box,
                        double cap, SupportResult& result) {
  const double v = o.voxel_mm;
  Shell s;
  s.bed_z = result.base_z_mm;
  shape_skin(low, o, cap, s);
  const double cx = 0.5 * (box.min.x() + box.max.x()), cy = 0.5 * (box.min.y() + box.max.y());
  const std::vector<std::uint8_t> needs = cells_needing_ribs(o, s);
  add_ribs(o, needs, cx, cy, s);
  const int spacing = std::max(2, static_cast<int>(std::lround(o.rib_spacing_mm / v)));
  add_feet_beyond_the_skin(low, o, spacing, static_cast<int>(std::lround(cx / v)),
                           static_cast<int>(std::lround(cy / v)), s);
  result.anchor_walls = anchor_bridges(o, needs, s);
  std::vector<std::uint8_t> columns(s.top.values.size(), 0);
  for (std::size_t q = 0; q < columns.size(); ++q) columns[q] = s.top.values[q] != kEmpty;
  result.pillars = add_pillars_under_islands(needs, s) + add_pillars_under_islands(columns, s);
  double highest = kEmpty;
  for (double t : s.top.values) highest = std::max(highest, t);
  if (highest == kEmpty)
    throw InvalidMesh("supportgen: the mold has no footprint (is it a closed mesh?)");
  result.cradle_top_z_mm = highest;
  const LabelTab tab = place_label_tab(o, cx, box.min.y() - o.clearance_mm,
                                       grounded_front_y(o, cx, s) + v, result.base_z_mm);
  for (int j = low.j0; j < low.j0 + low.ny; ++j)
    for (int i = low.i0; i < low.i0 + low.nx; ++i)
      tab_top_at(tab, o, i * v, j * v, &result.label_pixels);
  const double zmax = std::max(highest, tab.top_z + o.label_emboss_mm);
  const Box3 field_box{
      Eigen::Vector3d(low.i0 * v, low.j0 * v, result.base_z_mm - 2 * v),
      Eigen::Vector3d((low.i0 + low.nx - 1) * v, (low.j0 + low.ny - 1) * v, zmax + 2 * v)};
  result.support_mm = contour_box_field(field_box, v, ShellField{o, s, tab});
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
  const double margin = std::max(o.rim_mm, o.wall_mm) + o.clearance_mm + 3 * v;
  const double cx = 0.5 * (box.min.x() + box.max.x());
  const double xmin = std::min(box.min.x() - margin, cx - 0.5 * label_w - 2.0 - 2 * v);
  const double xmax = std::max(box.max.x() + margin, cx + 0.5 * label_w + 2.0 + 2 * v);

  HeightGrid low;  // the mold's lower envelope per column (+inf where no mold)
  low.i0 = static_cast<int>(std::floor(xmin / v));
  low.j0 = static_cast<int>(std::floor((box.min.y() - margin - label_h - 4.0) / v)) - 1;
  low.nx = static_cast<int>(std::ceil(xmax / v)) - low.i0 + 1;
  low.ny = static_cast<int>(std::ceil((box.max.y() + margin) / v)) - low.j0 + 1;
  fill_lower_envelope(mold, v, low);
  if (o.shell)
    build_shell_cradle(low, o, box, cap, result);
  else
    build_solid_cradle(low, o, box, cap, result);
  result.volume_ml = signed_volume_ml(result.support_mm);
  return result;
}

}  // namespace flexcast
