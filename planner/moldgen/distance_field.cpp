#include "planner/moldgen/distance_field.h"

#include <openvdb/openvdb.h>
#include <openvdb/tools/Interpolation.h>
#include <openvdb/tools/MeshToVolume.h>
#include <openvdb/tools/VolumeToMesh.h>
#include <openvdb/tree/LeafManager.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <mutex>
#include <utility>

#include "planner/errors.h"
#include "planner/mesh/disjoint_sets.h"
#include "planner/mesh/edge_key.h"

namespace flexcast {
namespace {

void initialise_openvdb() {
  static std::once_flag once;
  std::call_once(once, [] { openvdb::initialize(); });
}

// Adds a triangle unless two of its corners are one point (adaptive meshing's merged blocks):
// such a triangle has no area, and dropping it leaves every other edge's two faces.
void add_triangle(std::uint32_t a, std::uint32_t b, std::uint32_t c, IndexedMesh* mesh) {
  if (a != b && b != c && c != a) mesh->triangles.push_back({a, b, c});
}

// Splits a quad along its shorter diagonal: better-shaped triangles, fewer folds.
void add_quad(const openvdb::Vec4I& q, IndexedMesh* mesh) {
  const double d02 = (mesh->positions[q[0]] - mesh->positions[q[2]]).squaredNorm();
  const double d13 = (mesh->positions[q[1]] - mesh->positions[q[3]]).squaredNorm();
  if (d02 <= d13) {
    add_triangle(q[0], q[1], q[2], mesh);
    add_triangle(q[0], q[2], q[3], mesh);
  } else {
    add_triangle(q[0], q[1], q[3], mesh);
    add_triangle(q[1], q[2], q[3], mesh);
  }
}

// OpenVDB's volumeToMesh (shared points, quads and triangles) as an outward triangle mesh. With
// `adaptivity` above 0, voxels of a leaf merge into regions of up to 8x8x8 with one point where
// their normals agree (1 - cos of any two within `adaptivity`), except the voxels active in
// `detail`, which keep one point each. `relax` lets OpenVDB move the points of triangles that face
// against the gradient to their neighbours' mean (off the zero level).
IndexedMesh mesh_from_grid(const openvdb::FloatGrid& grid, double adaptivity = 0,
                           const openvdb::BoolTree::ConstPtr& detail = nullptr, bool relax = true) {
  openvdb::tools::VolumeToMesh mesher(0.0, adaptivity, relax);
  if (detail) mesher.setAdaptivityMask(detail);
  mesher(grid);
  IndexedMesh mesh;
  mesh.positions.reserve(mesher.pointListSize());
  for (std::size_t i = 0; i < mesher.pointListSize(); ++i) {
    const openvdb::Vec3s& p = mesher.pointList()[i];
    mesh.positions.emplace_back(p.x(), p.y(), p.z());
  }
  const auto points = static_cast<std::uint32_t>(mesh.positions.size());
  for (std::size_t n = 0; n < mesher.polygonPoolListSize(); ++n) {
    const openvdb::tools::PolygonPool& pool = mesher.polygonPoolList()[n];
    for (std::size_t i = 0; i < pool.numTriangles(); ++i) {
      const openvdb::Vec3I& t = pool.triangle(i);
      if (std::max({t[0], t[1], t[2]}) >= points)
        throw SolverFailed("contour: OpenVDB gave a triangle with point " +
                           std::to_string(std::max({t[0], t[1], t[2]})) + " of " +
                           std::to_string(points));
      add_triangle(t[0], t[1], t[2], &mesh);
    }
    for (std::size_t i = 0; i < pool.numQuads(); ++i) {
      const openvdb::Vec4I& q = pool.quad(i);
      if (std::max({q[0], q[1], q[2], q[3]}) >= points)
        throw SolverFailed("contour: OpenVDB gave a quad with a point past " +
                           std::to_string(points));
      add_quad(q, &mesh);
    }
  }
  if (signed_volume_ml(mesh) < 0)
    for (Triangle& t : mesh.triangles) std::swap(t[1], t[2]);
  return mesh;
}

// Vertices where `mesh` is not a closed 2-manifold: on a degenerate face, on an edge that is not
// shared by exactly two faces in opposite directions, or whose faces form more than one fan.
std::vector<std::uint32_t> non_manifold_vertices(const IndexedMesh& mesh) {
  const auto corners = static_cast<std::uint32_t>(3 * mesh.triangles.size());
  const auto vertex = [&](std::uint32_t c) { return mesh.triangles[c / 3][c % 3]; };
  const auto next = [](std::uint32_t c) { return c - c % 3 + (c % 3 + 1) % 3; };
  std::vector<std::pair<std::uint64_t, std::uint32_t>> edges;  // edge, corner at its start
  edges.reserve(corners);
  for (std::uint32_t c = 0; c < corners; ++c)
    edges.emplace_back(edge_key(vertex(c), vertex(next(c))), c);
  std::sort(edges.begin(), edges.end());
  std::vector<char> bad(mesh.positions.size(), 0);
  DisjointSets fans(corners);
  for (std::size_t i = 0, j = 0; i < edges.size(); i = j) {
    while (j < edges.size() && edges[j].first == edges[i].first) ++j;
    const std::uint32_t a = edges[i].second, b = edges[i + 1 < j ? i + 1 : i].second;
    if (j - i != 2 || vertex(a) == vertex(next(a)) || vertex(a) != vertex(next(b))) {
      bad[vertex(a)] = bad[vertex(next(a))] = 1;
      continue;
    }
    fans.unite(a, next(b));
    fans.unite(next(a), b);
  }
  std::vector<std::uint32_t> fan(mesh.positions.size(), corners);
  for (std::uint32_t c = 0; c < corners; ++c) {
    const std::uint32_t root = fans.find(c), v = vertex(c);
    if (fan[v] == corners) fan[v] = root;
    if (fan[v] != root) bad[v] = 1;
  }
  std::vector<std::uint32_t> out;
  for (std::uint32_t v = 0; v < bad.size(); ++v)
    if (bad[v]) out.push_back(v);
  return out;
}

// The trilinear interpolant of a grid, the field whose zero crossings on the voxel edges the
// contour's points average: value (mm) and gradient (per mm) at a point in mm. One per thread.
class TrilinearField {
 public:
  explicit TrilinearField(const openvdb::FloatGrid& grid)
      : access_(grid.getConstAccessor()), xform_(grid.transform()) {}

  double value(const Eigen::Vector3d& p_mm, Eigen::Vector3d* gradient_per_mm) {
    const openvdb::Vec3d x = xform_.worldToIndex(openvdb::Vec3d(p_mm.x(), p_mm.y(), p_mm.z()));
    const openvdb::Coord c = openvdb::Coord::floor(x);
    const openvdb::Vec3d t = x - c.asVec3d();
    double f = 0;
    openvdb::Vec3d g(0.0);
    for (int corner = 0; corner < 8; ++corner) {
      const int i = corner & 1, j = (corner >> 1) & 1, k = corner >> 2;
      const double value = access_.getValue(c.offsetBy(i, j, k));
      const double wx = i ? t[0] : 1 - t[0], wy = j ? t[1] : 1 - t[1], wz = k ? t[2] : 1 - t[2];
      f += value * wx * wy * wz;
      g[0] += value * (i ? 1 : -1) * wy * wz;
      g[1] += value * wx * (j ? 1 : -1) * wz;
      g[2] += value * wx * wy * (k ? 1 : -1);
    }
    const openvdb::Vec3d world = xform_.baseMap()->applyIJT(g, x);
    *gradient_per_mm = Eigen::Vector3d(world[0], world[1], world[2]);
    return f;
  }

 private:
  openvdb::FloatGrid::ConstAccessor access_;
  const openvdb::math::Transform& xform_;
};

// Flags the points of `mesh` that OpenVDB's adaptive meshing placed for a merged block: every
// other point is one voxel's, the mean of its cell's edge crossings, as in the uniform contour
// (so is every point in a 2x2x2 block that `detail` touches: OpenVDB merges none of them).
std::vector<char> merged_points(const openvdb::FloatGrid& grid, const IndexedMesh& mesh,
                                const openvdb::BoolTree& detail) {
  namespace internal = openvdb::tools::volume_to_mesh_internal;
  std::vector<char> merged(mesh.positions.size(), 1);
  const openvdb::math::Transform& xform = grid.transform();
  const double same_mm = 1e-6 * xform.voxelSize()[0];
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, merged.size()), [&](const auto& range) {
    openvdb::FloatGrid::ConstAccessor access = grid.getConstAccessor();
    openvdb::tree::ValueAccessor<const openvdb::BoolTree> kept(detail);
    std::array<double, 8> values;
    std::array<openvdb::Vec3d, 4> points;
    for (std::size_t v = range.begin(); v != range.end(); ++v) {
      const Eigen::Vector3d& p = mesh.positions[v];
      const openvdb::Coord ijk =
          xform.worldToIndexNodeCentered(openvdb::Vec3d(p.x(), p.y(), p.z()));
      const openvdb::Coord even(ijk[0] & ~1, ijk[1] & ~1, ijk[2] & ~1);
      bool single = false;
      for (int k = 0; k < 8 && !single; ++k)
        single = kept.isValueOn(even.offsetBy(k & 1, (k >> 1) & 1, k >> 2));
      if (single) {
        merged[v] = 0;
        continue;
      }
      internal::getCellVertexValues(access, ijk, values);
      const std::uint8_t signs = internal::computeSignFlags(values, 0.0);
      if (signs == 0 || signs == 0xFF) continue;
      const std::size_t count = internal::computeCellPoints(points, values, signs, 0.0);
      for (std::size_t i = 0; i < count; ++i) {
        const openvdb::Vec3s q(xform.indexToWorld(points[i] + ijk.asVec3d()));
        if ((Eigen::Vector3d(q.x(), q.y(), q.z()) - p).norm() <= same_mm) merged[v] = 0;
      }
    }
  });
  return merged;
}

// Moves every merged point onto the zero level by Newton steps along the gradient (p -= f grad f
// / |grad f|^2); a point that does not settle within a voxel of where it was stays there.
void snap_merged_points(const openvdb::FloatGrid& grid, const std::vector<char>& merged,
                        IndexedMesh* mesh) {
  const double voxel_mm = grid.transform().voxelSize()[0];
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, merged.size()), [&](const auto& range) {
    TrilinearField field(grid);
    for (std::size_t v = range.begin(); v != range.end(); ++v) {
      if (!merged[v]) continue;
      Eigen::Vector3d p = mesh->positions[v], g;
      double f = field.value(p, &g);
      for (int step = 0; step < 8 && std::abs(f) > 1e-4 * voxel_mm && g.squaredNorm() > 0; ++step) {
        p -= f * g / g.squaredNorm();
        f = field.value(p, &g);
      }
      if (std::abs(f) <= 1e-4 * voxel_mm && (p - mesh->positions[v]).norm() <= voxel_mm)
        mesh->positions[v] = p;
    }
  });
}

// The voxels to keep at full detail so that no triangle with a merged corner lies farther than
// `max_error_mm` from the zero level (|f| / |grad f| at samples half a voxel apart) or faces
// against the gradient: for every such triangle, those of its merged corners and farthest sample.
std::vector<openvdb::Coord> stray_voxels(const openvdb::FloatGrid& grid, const IndexedMesh& mesh,
                                         const std::vector<char>& merged, double max_error_mm) {
  const openvdb::math::Transform& xform = grid.transform();
  const double voxel_mm = xform.voxelSize()[0];
  const auto voxel_of = [&](const Eigen::Vector3d& p) {
    return xform.worldToIndexNodeCentered(openvdb::Vec3d(p.x(), p.y(), p.z()));
  };
  std::mutex lock;
  std::vector<openvdb::Coord> out;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, mesh.triangles.size()), [&](const auto& r) {
    TrilinearField field(grid);
    std::vector<openvdb::Coord> found;
    for (std::size_t f = r.begin(); f != r.end(); ++f) {
      const Triangle& t = mesh.triangles[f];
      if (!merged[t[0]] && !merged[t[1]] && !merged[t[2]]) continue;
      const Eigen::Vector3d a = mesh.positions[t[0]], b = mesh.positions[t[1]],
                            c = mesh.positions[t[2]];
      const double longest = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
      const int n = std::max(2, static_cast<int>(std::ceil(longest / (0.5 * voxel_mm))));
      double worst_mm = 0;
      Eigen::Vector3d worst = a, g;
      for (int i = 0; i <= n; ++i)
        for (int j = 0; i + j <= n; ++j) {
          const Eigen::Vector3d p = a + (b - a) * (double(i) / n) + (c - a) * (double(j) / n);
          const double value = field.value(p, &g);
          const double d = g.squaredNorm() > 0 ? std::abs(value) / g.norm() : HUGE_VAL;
          if (d > worst_mm) worst_mm = d, worst = p;
        }
      field.value((a + b + c) / 3, &g);
      if (worst_mm <= max_error_mm && (b - a).cross(c - a).dot(g) > 0) continue;
      found.push_back(voxel_of(worst));
      for (int k = 0; k < 3; ++k)
        if (merged[t[k]]) found.push_back(voxel_of(mesh.positions[t[k]]));
    }
    const std::lock_guard<std::mutex> guard(lock);
    out.insert(out.end(), found.begin(), found.end());
  });
  return out;
}

// Keeps at full detail the blocks around every vertex of `mesh` that is not manifold (adaptive
// meshing can join two sheets of the surface at one point of a merged block) and the voxels
// `strays`; false when that adds nothing to `detail`.
bool refine_detail(const openvdb::FloatGrid& grid, const IndexedMesh& mesh,
                   const std::vector<openvdb::Coord>& strays, openvdb::BoolTree& detail) {
  const openvdb::Index64 before = detail.activeVoxelCount();
  const int block = openvdb::FloatTree::LeafNodeType::DIM;
  for (std::uint32_t v : non_manifold_vertices(mesh)) {
    const Eigen::Vector3d& p = mesh.positions[v];
    const openvdb::Coord ijk =
        grid.transform().worldToIndexNodeCentered(openvdb::Vec3d(p.x(), p.y(), p.z()));
    detail.sparseFill(openvdb::CoordBBox(ijk.offsetBy(-block), ijk.offsetBy(block)), true, true);
  }
  for (const openvdb::Coord& ijk : strays) detail.setValueOn(ijk);
  detail.voxelizeActiveTiles();  // OpenVDB reads the mask's leaves only
  return detail.activeVoxelCount() > before;
}

// The zero level of `grid`, adaptive outside `detail` and, when `max_error_mm` is above 0, with
// the merged points on the zero level and every stray triangle's blocks meshed again finer,
// round by round (at most kRounds), until no triangle strays or the strays left are single
// voxels'. Blocks around a vertex that is not manifold are kept at full detail; a mesh still not
// manifold after the rounds gives way to the uniform contour.
IndexedMesh mesh_within_error(const openvdb::FloatGrid& grid, double adaptivity,
                              double max_error_mm, openvdb::BoolTree::Ptr detail) {
  if (adaptivity <= 0) return mesh_from_grid(grid);
  constexpr int kRounds = 6;
  const bool bounded = max_error_mm > 0;
  if (!detail) detail = std::make_shared<openvdb::BoolTree>(false);
  for (int round = 0;; ++round) {
    IndexedMesh mesh = mesh_from_grid(grid, adaptivity, detail, !bounded);
    const std::vector<char> merged = merged_points(grid, mesh, *detail);
    std::vector<openvdb::Coord> strays;
    if (bounded) {
      snap_merged_points(grid, merged, &mesh);
      strays = stray_voxels(grid, mesh, merged, max_error_mm);
    }
    if (round == kRounds || !refine_detail(grid, mesh, strays, *detail))
      return non_manifold_vertices(mesh).empty() ? mesh : mesh_from_grid(grid);
  }
}

// OpenVDB grows the band outward giving each new voxel the distance to the nearest of the
// triangles its neighbours found. Where the nearest triangle changes (around concave parts) that
// misses the true nearest triangle and overestimates the distance, by up to a few tenths of a
// millimetre at a wall's distance: the mold's outer surface, an offset fifteen voxels out,
// wrinkled there into single-voxel bubbles and crumbs (loose fragments of the mold). A distance
// cannot grow faster than the way travelled, and every value is either exact or too large, so
// lowering each outside voxel to its 26 neighbours' value plus their spacing removes the excess
// and never goes below the true distance.
void relax_exterior(openvdb::FloatGrid& grid, double voxel_mm, double from_mm, int iterations) {
  std::array<openvdb::Coord, 26> offsets;
  std::array<float, 26> spacing;
  int n = 0;
  for (int x = -1; x <= 1; ++x)
    for (int y = -1; y <= 1; ++y)
      for (int z = -1; z <= 1; ++z) {
        if (x == 0 && y == 0 && z == 0) continue;
        offsets[n] = openvdb::Coord(x, y, z);
        spacing[n++] = static_cast<float>(voxel_mm * std::sqrt(double(x * x + y * y + z * z)));
      }
  const auto from = static_cast<float>(from_mm);
  for (int i = 0; i < iterations; ++i) {
    const openvdb::FloatGrid::Ptr before = grid.deepCopy();
    openvdb::tree::LeafManager<openvdb::FloatTree> leaves(grid.tree());
    leaves.foreach ([&](openvdb::FloatTree::LeafNodeType& leaf, std::size_t) {
      openvdb::FloatGrid::ConstAccessor read = before->getConstAccessor();
      for (auto it = leaf.beginValueOn(); it; ++it) {
        float value = *it;
        if (value < from) continue;
        for (int k = 0; k < 26; ++k) {
          const openvdb::Coord c = it.getCoord() + offsets[k];
          if (read.isValueOn(c)) value = std::min(value, read.getValue(c) + spacing[k]);
        }
        it.setValue(value);
      }
    });
  }
}

}  // namespace

struct DistanceField::Impl {
  openvdb::FloatGrid::Ptr grid;
  double voxel = 0;
  double sample(const Eigen::Vector3d& p) const {
    openvdb::tools::GridSampler<openvdb::FloatGrid, openvdb::tools::BoxSampler> sampler(*grid);
    return sampler.wsSample(openvdb::Vec3d(p.x(), p.y(), p.z()));
  }
};

DistanceField::DistanceField(const IndexedMesh& mesh_mm, double voxel_mm, double outside_band_mm,
                             double inside_band_mm)
    : impl_(std::make_unique<Impl>()) {
  initialise_openvdb();
  if (!(voxel_mm > 0))
    throw UsageError("voxel size must be positive, got " + std::to_string(voxel_mm));
  impl_->voxel = voxel_mm;
  std::vector<openvdb::Vec3s> points;
  points.reserve(mesh_mm.positions.size());
  for (const Eigen::Vector3d& p : mesh_mm.positions)
    points.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()),
                        static_cast<float>(p.z()));
  std::vector<openvdb::Vec3I> triangles;
  triangles.reserve(mesh_mm.triangles.size());
  for (const Triangle& t : mesh_mm.triangles) triangles.emplace_back(t[0], t[1], t[2]);
  const auto xform = openvdb::math::Transform::createLinearTransform(voxel_mm);
  const float ex = static_cast<float>(std::max(3.0, outside_band_mm / voxel_mm));
  const float in = static_cast<float>(std::max(3.0, inside_band_mm / voxel_mm));
  for (openvdb::Vec3s& p : points) p = xform->worldToIndex(p);
  const openvdb::tools::QuadAndTriangleDataAdapter<openvdb::Vec3s, openvdb::Vec3I> adapter(
      points, triangles);
  impl_->grid = openvdb::tools::meshToVolume<openvdb::FloatGrid>(
      adapter, *xform, ex, in, openvdb::tools::DISABLE_RENORMALIZATION);
  relax_exterior(*impl_->grid, voxel_mm, 3 * voxel_mm, 3);
}

DistanceField::~DistanceField() = default;
DistanceField::DistanceField(DistanceField&&) noexcept = default;
DistanceField& DistanceField::operator=(DistanceField&&) noexcept = default;

double DistanceField::voxel_mm() const {
  return impl_->voxel;
}

double DistanceField::signed_distance_mm(const Eigen::Vector3d& p_mm) const {
  return impl_->sample(p_mm);
}

Eigen::Vector3d DistanceField::gradient(const Eigen::Vector3d& p_mm) const {
  const double h = 0.5 * impl_->voxel;
  Eigen::Vector3d g;
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d e = Eigen::Vector3d::Zero();
    e[k] = h;
    g[k] = impl_->sample(p_mm + e) - impl_->sample(p_mm - e);
  }
  const double n = g.norm();
  return n > 0 ? Eigen::Vector3d(g / n) : Eigen::Vector3d(0, 0, 1);
}

Eigen::Vector3d DistanceField::project_to_surface(const Eigen::Vector3d& p_mm) const {
  Eigen::Vector3d p = p_mm;
  for (int i = 0; i < 4; ++i) p -= impl_->sample(p) * gradient(p);
  return p;
}

double DistanceField::inside_volume_ml() const {
  const double v = impl_->voxel;
  double voxels = 0;
  for (auto it = impl_->grid->cbeginValueAll(); it; ++it) {
    const double phi = *it;
    const double inside = std::clamp(0.5 - phi / v, 0.0, 1.0);
    if (inside > 0) voxels += inside * static_cast<double>(it.getVoxelCount());
  }
  return voxels * v * v * v / 1000.0;
}

std::size_t DistanceField::active_voxels() const {
  return impl_->grid->activeVoxelCount();
}

IndexedMesh DistanceField::zero_surface() const {
  return mesh_from_grid(*impl_->grid);
}

namespace {

// The derived field sampled at every voxel of the band and of the boxes around it.
openvdb::FloatGrid::Ptr sample_derived(const openvdb::FloatGrid& base, double voxel_mm,
                                       const std::vector<Box3>& extra_boxes_mm,
                                       const DerivedField& field) {
  const float background = std::max(base.background(), static_cast<float>(4 * voxel_mm));
  openvdb::FloatGrid::Ptr out = openvdb::FloatGrid::create(background);
  out->setTransform(base.transform().copy());
  out->tree().topologyUnion(base.tree());
  for (const Box3& box : extra_boxes_mm) {
    const openvdb::Coord lo = base.transform().worldToIndexNodeCentered(
        openvdb::Vec3d(box.min.x(), box.min.y(), box.min.z()));
    const openvdb::Coord hi = base.transform().worldToIndexNodeCentered(
        openvdb::Vec3d(box.max.x(), box.max.y(), box.max.z()));
    out->tree().sparseFill(openvdb::CoordBBox(lo.offsetBy(-2), hi.offsetBy(2)), background, true);
  }
  out->tree().voxelizeActiveTiles();
  const openvdb::math::Transform& xform = out->transform();
  openvdb::tree::LeafManager<openvdb::FloatTree> leaves(out->tree());
  leaves.foreach ([&](openvdb::FloatTree::LeafNodeType& leaf, std::size_t) {
    openvdb::FloatGrid::ConstAccessor base_access = base.getConstAccessor();
    for (auto it = leaf.beginValueOn(); it; ++it) {
      const openvdb::Coord ijk = it.getCoord();
      const openvdb::Vec3d w = xform.indexToWorld(ijk);
      it.setValue(field(Eigen::Vector3d(w.x(), w.y(), w.z()), base_access.getValue(ijk)));
    }
  });
  return out;
}

// The voxels within two voxels of the zero level of `out` that `detail` marks (null when the
// meshing is not adaptive or nothing is marked).
openvdb::BoolTree::Ptr detail_mask(const openvdb::FloatGrid& out, const openvdb::FloatGrid& base,
                                   double voxel_mm, double adaptivity,
                                   const ContourOptions& contour) {
  if (adaptivity <= 0 || !contour.detail) return nullptr;
  auto mask = std::make_shared<openvdb::BoolTree>(out.tree(), false, openvdb::TopologyCopy());
  const auto near_mm = static_cast<float>(2 * voxel_mm);
  const openvdb::math::Transform& xform = out.transform();
  openvdb::tree::LeafManager<openvdb::BoolTree> leaves(*mask);
  leaves.foreach ([&](openvdb::BoolTree::LeafNodeType& leaf, std::size_t) {
    openvdb::FloatGrid::ConstAccessor out_access = out.getConstAccessor();
    openvdb::FloatGrid::ConstAccessor base_access = base.getConstAccessor();
    for (auto it = leaf.beginValueOn(); it; ++it) {
      const openvdb::Coord ijk = it.getCoord();
      const openvdb::Vec3d w = xform.indexToWorld(ijk);
      const bool keep =
          std::abs(out_access.getValue(ijk)) <= near_mm &&
          contour.detail(Eigen::Vector3d(w.x(), w.y(), w.z()), base_access.getValue(ijk));
      if (!keep) it.setValueOff();
    }
  });
  return mask;
}

}  // namespace

IndexedMesh DistanceField::contour_derived(const std::vector<Box3>& extra_boxes_mm,
                                           const DerivedField& field,
                                           const std::vector<Eigen::Vector3d>& probes_mm,
                                           std::vector<double>* probe_values,
                                           const ContourOptions& contour) const {
  const double adaptivity =
      contour.adaptivity.value_or(contour_adaptivity(contour.max_error_mm, impl_->voxel));
  if (!(adaptivity >= 0 && adaptivity <= 1))
    throw UsageError("contour adaptivity must be in [0, 1], got " + std::to_string(adaptivity));
  if (!(contour.max_error_mm >= 0))
    throw UsageError("contour error bound must be 0 (none) or more millimetres, got " +
                     std::to_string(contour.max_error_mm));
  const openvdb::FloatGrid::Ptr out =
      sample_derived(*impl_->grid, impl_->voxel, extra_boxes_mm, field);
  if (probe_values) {
    probe_values->clear();
    openvdb::tools::GridSampler<openvdb::FloatGrid, openvdb::tools::BoxSampler> sampler(*out);
    for (const Eigen::Vector3d& p : probes_mm)
      probe_values->push_back(sampler.wsSample(openvdb::Vec3d(p.x(), p.y(), p.z())));
  }
  return mesh_within_error(*out, adaptivity, contour.max_error_mm,
                           detail_mask(*out, *impl_->grid, impl_->voxel, adaptivity, contour));
}

IndexedMesh contour_box_field(const Box3& box_mm, double voxel_mm, const PointField& field) {
  initialise_openvdb();
  if (!(voxel_mm > 0))
    throw UsageError("voxel size must be positive, got " + std::to_string(voxel_mm));
  const float background = static_cast<float>(4 * voxel_mm);
  openvdb::FloatGrid::Ptr grid = openvdb::FloatGrid::create(background);
  grid->setTransform(openvdb::math::Transform::createLinearTransform(voxel_mm));
  const openvdb::math::Transform& xform = grid->transform();
  const openvdb::Coord lo = xform.worldToIndexNodeCentered(
      openvdb::Vec3d(box_mm.min.x(), box_mm.min.y(), box_mm.min.z()));
  const openvdb::Coord hi = xform.worldToIndexNodeCentered(
      openvdb::Vec3d(box_mm.max.x(), box_mm.max.y(), box_mm.max.z()));
  grid->tree().sparseFill(openvdb::CoordBBox(lo, hi), background, true);
  grid->tree().voxelizeActiveTiles();
  openvdb::tree::LeafManager<openvdb::FloatTree> leaves(grid->tree());
  leaves.foreach ([&](openvdb::FloatTree::LeafNodeType& leaf, std::size_t) {
    for (auto it = leaf.beginValueOn(); it; ++it) {
      const openvdb::Vec3d w = xform.indexToWorld(it.getCoord());
      it.setValue(std::min(background, field(Eigen::Vector3d(w.x(), w.y(), w.z()))));
    }
  });
  return mesh_from_grid(*grid);
}

double contour_adaptivity(double max_error_mm, double voxel_mm) {
  if (!(max_error_mm > 0 && voxel_mm > 0)) return 0;
  return std::min(1.0, 1 - std::cos(std::min(M_PI / 2, max_error_mm / voxel_mm)));
}

double signed_volume_ml(const IndexedMesh& mesh_mm) {
  double six_v = 0;
  for (const Triangle& t : mesh_mm.triangles)
    six_v += mesh_mm.positions[t[0]].dot(mesh_mm.positions[t[1]].cross(mesh_mm.positions[t[2]]));
  return six_v / 6.0 / 1000.0;
}

}  // namespace flexcast
