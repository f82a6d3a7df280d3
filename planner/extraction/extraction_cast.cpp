#include "planner/extraction/extraction_cast.h"

#include <embree3/rtcore.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <unordered_map>

#include "planner/errors.h"
#include "planner/mesh/edge_key.h"

namespace flexcast {
namespace {

// Which feature of a triangle holds the closest point: a vertex (0..2), an edge (3..5: edge k
// runs from corner k to corner k+1) or the interior (6).
struct TriangleClosest {
  Eigen::Vector3d point;
  int feature = 6;
};

// Ericson, Real-Time Collision Detection, 5.1.5, with the Voronoi region reported.
TriangleClosest closest_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                    const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return {a, 0};
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return {b, 1};
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return {a + ab * (d1 / (d1 - d3)), 3};
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return {c, 2};
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return {a + ac * (d2 / (d2 - d6)), 5};
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return {b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6))), 4};
  const double denom = 1.0 / (va + vb + vc);
  return {a + ab * (vb * denom) + ac * (vc * denom), 6};
}

struct ExtractionCastData {
  IndexedMesh mesh;
  std::vector<Eigen::Vector3d> face_normal;                 // unit
  std::vector<Eigen::Vector3d> vertex_pseudonormal;         // angle weighted
  std::vector<std::array<Eigen::Vector3d, 3>> edge_normal;  // per face corner edge
};

struct QueryState {
  const ExtractionCastData* data;
  Eigen::Vector3d p;
  double best_sq = std::numeric_limits<double>::infinity();
  std::uint32_t face = 0;
  TriangleClosest closest;
};

}  // namespace

struct ExtractionCast::Impl {
  ExtractionCastData data;
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  OrientedBox obb;
  double diagonal = 0;
  Eigen::Vector3d grid_origin{0, 0, 0};
  double cell = 1;
  Eigen::Vector3i dims{0, 0, 0};
  std::vector<float> values;

  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
  double at(int i, int j, int k) const {
    return values[(static_cast<std::size_t>(k) * dims.y() + j) * dims.x() + i];
  }
};

namespace {

bool point_query_callback(RTCPointQueryFunctionArguments* args) {
  auto* state = static_cast<QueryState*>(args->userPtr);
  const ExtractionCastData& d = *state->data;
  const Triangle& t = d.mesh.triangles[args->primID];
  const Eigen::Vector3d &a = d.mesh.positions[t[0]], &b = d.mesh.positions[t[1]],
                        &c3 = d.mesh.positions[t[2]];
  // Cheap reject: the triangle's box is already farther than the best distance.
  const Eigen::Vector3d lo = a.cwiseMin(b).cwiseMin(c3), hi = a.cwiseMax(b).cwiseMax(c3);
  if ((state->p - state->p.cwiseMax(lo).cwiseMin(hi)).squaredNorm() >= state->best_sq) return false;
  const TriangleClosest c = closest_on_triangle(state->p, a, b, c3);
  const double sq = (c.point - state->p).squaredNorm();
  if (sq < state->best_sq) {
    state->best_sq = sq;
    state->face = args->primID;
    state->closest = c;
    args->query->radius = static_cast<float>(std::sqrt(sq)) * 1.0001f + 1e-6f;
    return true;
  }
  return false;
}

}  // namespace

bool OrientedBox::contains(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d local = axes.transpose() * (p - centre);
  return (local.cwiseAbs().array() <= half_extent_mm.array()).all();
}

bool OrientedBox::intersects_triangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                      const Eigen::Vector3d& c) const {
  // Akenine-Möller's separating axis test in the box frame: 3 box axes, the triangle normal and
  // the 9 cross products of box axes with triangle edges.
  const Eigen::Vector3d v[3] = {axes.transpose() * (a - centre), axes.transpose() * (b - centre),
                                axes.transpose() * (c - centre)};
  const Eigen::Vector3d& h = half_extent_mm;
  auto separated = [&](const Eigen::Vector3d& axis) {
    const double r =
        h.x() * std::abs(axis.x()) + h.y() * std::abs(axis.y()) + h.z() * std::abs(axis.z());
    const double p0 = axis.dot(v[0]), p1 = axis.dot(v[1]), p2 = axis.dot(v[2]);
    return std::min({p0, p1, p2}) > r || std::max({p0, p1, p2}) < -r;
  };
  for (int k = 0; k < 3; ++k)
    if (separated(Eigen::Vector3d::Unit(k))) return false;
  const Eigen::Vector3d e[3] = {v[1] - v[0], v[2] - v[1], v[0] - v[2]};
  const Eigen::Vector3d n = e[0].cross(e[1]);
  if (n.squaredNorm() > 0 && separated(n)) return false;
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 3; ++j) {
      const Eigen::Vector3d axis = Eigen::Vector3d::Unit(k).cross(e[j]);
      if (axis.squaredNorm() > 1e-30 && separated(axis)) return false;
    }
  return true;
}

OrientedBox oriented_bounding_box(const IndexedMesh& mesh) {
  OrientedBox box;
  if (mesh.positions.empty()) return box;
  // Covariance of the surface itself (exact second moments of every triangle), so neither the
  // tessellation nor dense regions tilt the box.
  double total = 0;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
  for (const Triangle& t : mesh.triangles) {
    const Eigen::Vector3d &a = mesh.positions[t[0]], &b = mesh.positions[t[1]],
                          &c = mesh.positions[t[2]];
    const double area = 0.5 * (b - a).cross(c - a).norm();
    const Eigen::Vector3d g = (a + b + c) / 3.0;
    total += area;
    mean += area * g;
    second += area / 12.0 *
              (9.0 * g * g.transpose() + a * a.transpose() + b * b.transpose() + c * c.transpose());
  }
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();
  if (total > 0) {
    mean /= total;
    const Eigen::Matrix3d cov = second / total - mean * mean.transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
    axes = eig.eigenvectors();
    if (axes.determinant() < 0) axes.col(0) = -axes.col(0);
  }
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (const Eigen::Vector3d& p : mesh.positions) {
    const Eigen::Vector3d l = axes.transpose() * p;
    lo = lo.cwiseMin(l);
    hi = hi.cwiseMax(l);
  }
  box.axes = axes;
  box.centre = axes * (0.5 * (lo + hi));
  box.half_extent_mm = 0.5 * (hi - lo);
  return box;
}

namespace {

// Face normals, angle-weighted vertex pseudonormals and edge normals (Bærentzen & Aanæs 2005:
// they give the sign of the distance at vertices and edges). Returns the surface area, mm².
double compute_pseudonormals(ExtractionCastData& d) {
  const std::size_t nf = d.mesh.triangles.size(), nv = d.mesh.positions.size();
  d.face_normal.resize(nf);
  d.vertex_pseudonormal.assign(nv, Eigen::Vector3d::Zero());
  d.edge_normal.resize(nf);
  std::unordered_map<std::uint64_t, Eigen::Vector3d> edge_sum;
  double area = 0;
  for (std::size_t f = 0; f < nf; ++f) {
    const Triangle& t = d.mesh.triangles[f];
    const Eigen::Vector3d n = (d.mesh.positions[t[1]] - d.mesh.positions[t[0]])
                                  .cross(d.mesh.positions[t[2]] - d.mesh.positions[t[0]]);
    area += 0.5 * n.norm();
    d.face_normal[f] = n.norm() > 0 ? Eigen::Vector3d(n.normalized()) : Eigen::Vector3d::UnitZ();
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d e1 = d.mesh.positions[t[(k + 1) % 3]] - d.mesh.positions[t[k]];
      const Eigen::Vector3d e2 = d.mesh.positions[t[(k + 2) % 3]] - d.mesh.positions[t[k]];
      const double denom = e1.norm() * e2.norm();
      const double angle = denom > 0 ? std::acos(std::clamp(e1.dot(e2) / denom, -1.0, 1.0)) : 0;
      d.vertex_pseudonormal[t[k]] += angle * d.face_normal[f];
      edge_sum.try_emplace(edge_key(t[k], t[(k + 1) % 3]), Eigen::Vector3d::Zero()).first->second +=
          d.face_normal[f];
    }
  }
  for (Eigen::Vector3d& n : d.vertex_pseudonormal)
    if (n.norm() > 0) n.normalize();
  for (std::size_t f = 0; f < nf; ++f) {
    const Triangle& t = d.mesh.triangles[f];
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d s = edge_sum.at(edge_key(t[k], t[(k + 1) % 3]));
      d.edge_normal[f][k] = s.norm() > 0 ? Eigen::Vector3d(s.normalized()) : d.face_normal[f];
    }
  }
  return area;
}

}  // namespace

ExtractionCast::ExtractionCast(const IndexedMesh& cast_mm, const ExtractionCastOptions& options)
    : impl_(std::make_unique<Impl>()) {
  ExtractionCastData& d = impl_->data;
  d.mesh = cast_mm;
  if (d.mesh.triangles.empty())
    throw InvalidMesh("the cast has no faces; give a closed mesh of the object");
  if (options.grid_cells_longest < 4)
    throw UsageError("ExtractionCastOptions::grid_cells_longest must be at least 4, got " +
                     std::to_string(options.grid_cells_longest));
  if (!(compute_pseudonormals(d) > 0))
    throw InvalidMesh("the cast has zero area; give a closed mesh of the object");
  build_point_query_scene();
  sample_distance_grid(options.grid_cells_longest);
}

void ExtractionCast::build_point_query_scene() {
  const ExtractionCastData& d = impl_->data;
  const std::size_t nf = d.mesh.triangles.size(), nv = d.mesh.positions.size();
  // No "threads=1": with TBB, Embree enforces it with a process-wide tbb::global_control, which
  // made every TBB loop of the process (the Unfolder's batches included) run on one thread.
  impl_->device = rtcNewDevice(nullptr);
  if (!impl_->device)
    throw SolverFailed("Embree could not create a device for the cast's point queries");
  impl_->scene = rtcNewScene(impl_->device);
  rtcSetSceneFlags(impl_->scene, RTC_SCENE_FLAG_ROBUST);
  RTCGeometry geometry = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0,
                                                         RTC_FORMAT_FLOAT3, 3 * sizeof(float), nv));
  for (std::size_t v = 0; v < nv; ++v)
    for (int k = 0; k < 3; ++k) vb[3 * v + k] = static_cast<float>(d.mesh.positions[v][k]);
  auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
      geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), nf));
  for (std::size_t f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) ib[3 * f + k] = d.mesh.triangles[f][k];
  rtcCommitGeometry(geometry);
  rtcAttachGeometry(impl_->scene, geometry);
  rtcReleaseGeometry(geometry);
  // Built on one thread, so the hierarchy (and the order ties are met in) never varies.
  tbb::task_arena(1).execute([&] { rtcCommitScene(impl_->scene); });
}

void ExtractionCast::sample_distance_grid(int grid_cells_longest) {
  const ExtractionCastData& d = impl_->data;
  impl_->obb = oriented_bounding_box(d.mesh);
  const BoundingBox bb = bounding_box(d.mesh);
  impl_->diagonal = bb.size().norm();
  // Pad by a third of the diagonal, where the detaching force reaches zero.
  const double pad = impl_->diagonal / 3.0;
  const Eigen::Vector3d lo = bb.min - Eigen::Vector3d::Constant(pad);
  const Eigen::Vector3d span = bb.size() + Eigen::Vector3d::Constant(2 * pad);
  impl_->cell = span.maxCoeff() / grid_cells_longest;
  impl_->grid_origin = lo;
  for (int k = 0; k < 3; ++k)
    impl_->dims[k] = static_cast<int>(std::ceil(span[k] / impl_->cell)) + 1;
  const Eigen::Vector3i dims = impl_->dims;
  impl_->values.resize(static_cast<std::size_t>(dims.x()) * dims.y() * dims.z());
  tbb::parallel_for(0, dims.z(), [&](int k) {
    for (int j = 0; j < dims.y(); ++j)
      for (int i = 0; i < dims.x(); ++i) {
        const Eigen::Vector3d p = lo + impl_->cell * Eigen::Vector3d(i, j, k);
        impl_->values[(static_cast<std::size_t>(k) * dims.y() + j) * dims.x() + i] =
            static_cast<float>(closest_point(p).signed_distance_mm);
      }
  });
}

ExtractionCast::~ExtractionCast() = default;

double ExtractionCast::bbox_diagonal_mm() const {
  return impl_->diagonal;
}
const OrientedBox& ExtractionCast::oriented_box() const {
  return impl_->obb;
}
double ExtractionCast::grid_cell_mm() const {
  return impl_->cell;
}
const IndexedMesh& ExtractionCast::mesh() const {
  return impl_->data.mesh;
}

CastSurfacePoint ExtractionCast::closest_point(const Eigen::Vector3d& p,
                                               double search_radius_mm) const {
  const ExtractionCastData& d = impl_->data;
  QueryState state;
  state.data = &d;
  state.p = p;
  for (double radius : {search_radius_mm, std::numeric_limits<double>::infinity()}) {
    RTCPointQuery query;
    query.x = static_cast<float>(p.x());
    query.y = static_cast<float>(p.y());
    query.z = static_cast<float>(p.z());
    query.time = 0;
    query.radius = static_cast<float>(radius);
    RTCPointQueryContext context;
    rtcInitPointQueryContext(&context);
    rtcPointQuery(impl_->scene, &query, &context, point_query_callback, &state);
    if (std::isfinite(state.best_sq)) break;
  }
  CastSurfacePoint out;
  out.face = state.face;
  out.point = state.closest.point;
  const Triangle& t = d.mesh.triangles[state.face];
  // Which feature holds the point decides the sign, and two faces can tie (a vertex or an edge
  // they share, found in BVH order): classify by barycentric coordinates with a tolerance so the
  // same point always picks the same vertex or edge pseudonormal.
  int feature = 6;
  {
    const Eigen::Vector3d &a = d.mesh.positions[t[0]], &b = d.mesh.positions[t[1]],
                          &c = d.mesh.positions[t[2]];
    const Eigen::Vector3d n = (b - a).cross(c - a);
    const double twice = n.squaredNorm();
    Eigen::Vector3d bary(1.0 / 3, 1.0 / 3, 1.0 / 3);
    if (twice > 0) {
      bary[0] = (c - b).cross(out.point - b).dot(n) / twice;
      bary[1] = (a - c).cross(out.point - c).dot(n) / twice;
      bary[2] = 1 - bary[0] - bary[1];
    }
    constexpr double kTol = 1e-9;
    int zero = 0, kept = -1, dropped = -1;
    for (int k = 0; k < 3; ++k) {
      if (bary[k] <= kTol) {
        ++zero;
        dropped = k;
      } else {
        kept = k;
      }
    }
    if (zero >= 2)
      feature = kept;  // at corner `kept`
    else if (zero == 1)
      feature = 3 + (dropped + 1) % 3;  // on the edge opposite corner `dropped`
  }
  Eigen::Vector3d pseudo;
  if (feature < 3)
    pseudo = d.vertex_pseudonormal[t[feature]];
  else if (feature < 6)
    pseudo = d.edge_normal[state.face][feature - 3];
  else
    pseudo = d.face_normal[state.face];
  const Eigen::Vector3d offset = p - out.point;
  const double distance = offset.norm();
  const bool inside = offset.dot(pseudo) < 0;
  out.signed_distance_mm = inside ? -distance : distance;
  out.normal = distance > 1e-9 * std::max(1.0, impl_->diagonal)
                   ? Eigen::Vector3d(offset / distance * (inside ? -1 : 1))
                   : pseudo;
  return out;
}

double ExtractionCast::grid_signed_distance_mm(const Eigen::Vector3d& p) const {
  const Impl& g = *impl_;
  const Eigen::Vector3d local = (p - g.grid_origin) / g.cell;
  Eigen::Vector3d clamped;
  for (int k = 0; k < 3; ++k) clamped[k] = std::clamp(local[k], 0.0, g.dims[k] - 1.000001);
  const double outside = (local - clamped).norm() * g.cell;
  const int i = static_cast<int>(clamped.x()), j = static_cast<int>(clamped.y()),
            k = static_cast<int>(clamped.z());
  const double fx = clamped.x() - i, fy = clamped.y() - j, fz = clamped.z() - k;
  auto lerp = [](double a, double b, double t) { return a + (b - a) * t; };
  const double c00 = lerp(g.at(i, j, k), g.at(i + 1, j, k), fx);
  const double c10 = lerp(g.at(i, j + 1, k), g.at(i + 1, j + 1, k), fx);
  const double c01 = lerp(g.at(i, j, k + 1), g.at(i + 1, j, k + 1), fx);
  const double c11 = lerp(g.at(i, j + 1, k + 1), g.at(i + 1, j + 1, k + 1), fx);
  return lerp(lerp(c00, c10, fy), lerp(c01, c11, fy), fz) + outside;
}

Eigen::Vector3d ExtractionCast::grid_distance_gradient(const Eigen::Vector3d& p) const {
  const double h = 0.5 * impl_->cell;
  Eigen::Vector3d g;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d e = h * Eigen::Vector3d::Unit(k);
    g[k] = (grid_signed_distance_mm(p + e) - grid_signed_distance_mm(p - e)) / (2 * h);
  }
  return g;
}

}  // namespace flexcast
