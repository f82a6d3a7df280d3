#include "planner/moldgen/distance_field.h"

#include <openvdb/openvdb.h>
#include <openvdb/tools/Interpolation.h>
#include <openvdb/tools/MeshToVolume.h>
#include <openvdb/tools/VolumeToMesh.h>
#include <openvdb/tree/LeafManager.h>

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
// `detail`, which keep one point each.
IndexedMesh mesh_from_grid(const openvdb::FloatGrid& grid, double adaptivity = 0,
                           const openvdb::BoolTree::ConstPtr& detail = nullptr) {
  openvdb::tools::VolumeToMesh mesher(0.0, adaptivity, true);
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

// The zero level of `grid`, adaptive outside `detail`. Adaptive meshing can join two sheets of
// the surface at one point of a merged block; the blocks around every vertex that is not
// manifold are then kept at full detail and the grid meshed again, until none is left (at most
// four rounds: at adaptivity 0 the mesh is that of every voxel).
IndexedMesh mesh_keeping_manifold(const openvdb::FloatGrid& grid, double adaptivity,
                                  openvdb::BoolTree::Ptr detail) {
  IndexedMesh mesh = mesh_from_grid(grid, adaptivity, detail);
  if (adaptivity <= 0) return mesh;
  if (!detail) detail = std::make_shared<openvdb::BoolTree>(false);
  for (int round = 0; round < 4; ++round) {
    const std::vector<std::uint32_t> bad = non_manifold_vertices(mesh);
    if (bad.empty()) break;
    const int block = openvdb::FloatTree::LeafNodeType::DIM;
    for (std::uint32_t v : bad) {
      const Eigen::Vector3d& p = mesh.positions[v];
      const openvdb::Coord ijk =
          grid.transform().worldToIndexNodeCentered(openvdb::Vec3d(p.x(), p.y(), p.z()));
      detail->sparseFill(openvdb::CoordBBox(ijk.offsetBy(-block), ijk.offsetBy(block)), true, true);
    }
    mesh = mesh_from_grid(grid, adaptivity, detail);
  }
  return mesh;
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
                                   double voxel_mm, const ContourOptions& contour) {
  if (contour.adaptivity <= 0 || !contour.detail) return nullptr;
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
  if (!(contour.adaptivity >= 0 && contour.adaptivity <= 1))
    throw UsageError("contour adaptivity must be in [0, 1], got " +
                     std::to_string(contour.adaptivity));
  const openvdb::FloatGrid::Ptr out =
      sample_derived(*impl_->grid, impl_->voxel, extra_boxes_mm, field);
  if (probe_values) {
    probe_values->clear();
    openvdb::tools::GridSampler<openvdb::FloatGrid, openvdb::tools::BoxSampler> sampler(*out);
    for (const Eigen::Vector3d& p : probes_mm)
      probe_values->push_back(sampler.wsSample(openvdb::Vec3d(p.x(), p.y(), p.z())));
  }
  return mesh_keeping_manifold(*out, contour.adaptivity,
                               detail_mask(*out, *impl_->grid, impl_->voxel, contour));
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

double signed_volume_ml(const IndexedMesh& mesh_mm) {
  double six_v = 0;
  for (const Triangle& t : mesh_mm.triangles)
    six_v += mesh_mm.positions[t[0]].dot(mesh_mm.positions[t[1]].cross(mesh_mm.positions[t[2]]));
  return six_v / 6.0 / 1000.0;
}

}  // namespace flexcast
