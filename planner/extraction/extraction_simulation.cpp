#include "planner/extraction/extraction_simulation.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <Eigen/SVD>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <unordered_map>

#include "planner/errors.h"
#include "planner/extraction/geodesic_heat.h"
#include "planner/extraction/ldlt3_solver.h"
#include "planner/extraction/piece_remesh.h"
#include "planner/extraction/principal_stretch.h"
#include "planner/extraction/shell_operators.h"

namespace flexcast {
namespace {

// One row per vertex, x y z next to each other (the solver's layout).
using Positions = Ldlt3Solver::Columns3;

// A point on a mesh edge, tracked through the deformation: (1 - t) x_a + t x_b.
struct EdgePoint {
  std::uint32_t a = 0, b = 0;
  double t = 0;
  Eigen::Vector3d at(const Positions& x) const {
    return (1 - t) * x.row(a).transpose() + t * x.row(b).transpose();
  }
};

// A plane the vertex must stay above (n · (x − c) ≥ 0), refreshed every step.
struct ContactPlane {
  bool near = false;    // exact closest point known (within the band)
  bool active = false;  // constrains the vertex
  Eigen::Vector3d point{0, 0, 0};
  Eigen::Vector3d normal{0, 0, 1};
  double signed_distance_mm = 0;
};

void validate(const ExtractionOptions& o) {
  auto fail = [](const std::string& what) { throw UsageError("extraction options: " + what); };
  if (o.max_steps < 1) fail("max_steps must be at least 1, got " + std::to_string(o.max_steps));
  if (o.iterations_per_step < 1) fail("iterations_per_step must be at least 1");
  if (!(o.strain_stiffness > 0)) fail("strain_stiffness must be positive");
  if (!(o.bending_stiffness >= 0)) fail("bending_stiffness must not be negative");
  if (!(o.contact_stiffness >= 0)) fail("contact_stiffness must not be negative");
  if (!(o.velocity_damping >= 0 && o.velocity_damping <= 1))
    fail("velocity_damping must be in [0, 1]");
  if (!(o.inner_fraction > 0 && o.inner_fraction <= 1)) fail("inner_fraction must be in (0, 1]");
  if (!(o.isoline_spacing > 0)) fail("isoline_spacing must be positive");
  if (!(o.abort_stretch > 1)) fail("abort_stretch must exceed 1");
  if (o.target_edge_mm < 0) fail("target_edge_mm must not be negative");
  if (o.extremity_starts < 0) fail("extremity_starts must not be negative");
}

// Best rigid motion x ↦ R (x − p̄) + q̄ taking the points `from` onto `to` (Kabsch 1976).
struct RigidMotion {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d from_centre{0, 0, 0}, to_centre{0, 0, 0};
  Eigen::Vector3d apply(const Eigen::Vector3d& x) const {
    return rotation * (x - from_centre) + to_centre;
  }
};

RigidMotion kabsch(const std::vector<Eigen::Vector3d>& from,
                   const std::vector<Eigen::Vector3d>& to) {
  RigidMotion m;
  const double n = static_cast<double>(from.size());
  for (std::size_t i = 0; i < from.size(); ++i) {
    m.from_centre += from[i] / n;
    m.to_centre += to[i] / n;
  }
  Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < from.size(); ++i)
    h += (from[i] - m.from_centre) * (to[i] - m.to_centre).transpose();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1 : 1;
  m.rotation = svd.matrixV() * d * svd.matrixU().transpose();
  return m;
}

bool ray_hits_triangle(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                       const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                       const Eigen::Vector3d& c) {
  // Möller–Trumbore.
  const Eigen::Vector3d e1 = b - a, e2 = c - a, p = dir.cross(e2);
  const double det = e1.dot(p);
  if (std::abs(det) < 1e-300) return false;
  const Eigen::Vector3d s = origin - a;
  const double u = s.dot(p) / det;
  if (u < 0 || u > 1) return false;
  const Eigen::Vector3d q = s.cross(e1);
  const double v = dir.dot(q) / det;
  if (v < 0 || u + v > 1) return false;
  return e2.dot(q) / det > 0;
}

// Runs body(i) for i in [0, count): in parallel (TBB) for counts of 1,024 or more, so one big
// evaluation can use cores its batch leaves idle. Every index writes only its own slots, so the
// result does not depend on the split; small pieces run serially.
template <class Body>
void for_each_index(std::size_t count, const Body& body) {
  constexpr std::size_t kGrain = 512;
  if (count < 2 * kGrain) {
    for (std::size_t i = 0; i < count; ++i) body(i);
    return;
  }
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, count, kGrain),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t i = r.begin(); i != r.end(); ++i) body(i);
                    });
}

class ExtractionSimulation {
 public:
  ExtractionSimulation(const ExtractionCast& cast, const IndexedMesh& piece,
                       const ExtractionOptions& options)
      : cast_(cast), options_(options), diagonal_(cast.bbox_diagonal_mm()) {
    PieceRemeshOptions remesh;
    remesh.target_edge_mm = options.target_edge_mm;
    PieceRemeshResult refined = remesh_piece(piece, remesh);
    mesh_storage_ = std::move(refined.mesh);
    source_face_ = std::move(refined.source_face);
    mesh_ = &mesh_storage_;
    n_ = mesh_->positions.size();
    build_system();
    const GeodesicHeatResult geo = geodesic_distance_from_border(*mesh_);
    if (geo.has_border) {
      border_distance_ = geo.distance_mm;
      build_moving_forces(geo.distance_mm, geo.face_gradient);
    }
  }

  /// The remeshed piece and its source faces, moved into `r` (call once, last).
  void hand_over_mesh(ExtractionResult& r) {
    r.simulation_mesh = std::move(mesh_storage_);
    r.simulation_source_face = std::move(source_face_);
  }

  /// Up to `count` geodesic extremities of the piece, most protruding first: farthest-point
  /// samples of the distance from its innermost vertex (the one farthest from the border), each
  /// with its distance field, all from one factorised heat flow. None for a closed piece.
  std::vector<std::pair<std::uint32_t, GeodesicHeatResult>> extremities(int count) const {
    std::vector<std::pair<std::uint32_t, GeodesicHeatResult>> tips;
    if (border_distance_.empty() || count <= 0) return tips;
    const GeodesicHeatSolver geodesics(*mesh_);
    const auto heart = static_cast<std::uint32_t>(
        std::max_element(border_distance_.begin(), border_distance_.end()) -
        border_distance_.begin());
    std::vector<double> nearest = geodesics.distance_from_vertices({heart}).distance_mm;
    for (int k = 0; k < count; ++k) {
      const auto tip = static_cast<std::uint32_t>(std::max_element(nearest.begin(), nearest.end()) -
                                                  nearest.begin());
      if (!(nearest[tip] > 0)) break;
      GeodesicHeatResult from_tip = geodesics.distance_from_vertices({tip});
      for (std::size_t i = 0; i < n_; ++i)
        nearest[i] = std::min(nearest[i], from_tip.distance_mm[i]);
      tips.emplace_back(tip, std::move(from_tip));
    }
    return tips;
  }

  /// Moving forces that peel the piece from its extremity: the field grows towards the tip (the
  /// distance from the vertex farthest from it, as the distance to the tip falls), so the
  /// isolines move towards the tip and the vertices nearest it are pulled.
  void use_peel(const GeodesicHeatResult& from_tip) {
    const double far = *std::max_element(from_tip.distance_mm.begin(), from_tip.distance_mm.end());
    std::vector<double> phi(n_);
    for (std::size_t i = 0; i < n_; ++i) phi[i] = std::max(0.0, far - from_tip.distance_mm[i]);
    std::vector<Eigen::Vector3d> gradient(from_tip.face_gradient.size());
    for (std::size_t f = 0; f < gradient.size(); ++f) gradient[f] = -from_tip.face_gradient[f];
    build_moving_forces(phi, gradient);
  }

  /// Rest position of simulation vertex `v`, mm.
  Eigen::Vector3d rest_position(std::uint32_t v) const { return mesh_->positions[v]; }

  /// One extraction from the rest shape with the current moving forces, stopping once the stretch
  /// passes `abort_stretch`.
  ExtractionResult run(double abort_stretch) {
    result_ = ExtractionResult{};
    reset_to_rest();
    checkpoint_ = x_;
    window_speed_mm_per_step_ = std::numeric_limits<double>::infinity();
    const std::size_t nt = mesh_->triangles.size();
    result_.simulation_face_max_stretch.assign(nt, 1.0);
    result_.max_principal_stretch = 1.0;
    result_.status = ExtractionStatus::kInfeasible;
    planes_.assign(n_, ContactPlane{});
    for (int step = 1; step <= options_.max_steps; ++step) {
      result_.steps = step;
      advance();
      const double stretch = measure_stretch();
      if (options_.record_frames_every > 0 && step % options_.record_frames_every == 0)
        record_frame(step);
      if (stretch > abort_stretch) {
        result_.status = ExtractionStatus::kAborted;
        break;
      }
      if (free_of_cast()) {
        result_.status = ExtractionStatus::kExtracted;
        break;
      }
      if (options_.stop_at_rest && step % kRestWindow == 0 && cannot_leave_in_time(step)) break;
    }
    if (options_.record_frames_every > 0 &&
        (result_.frame_steps.empty() || result_.frame_steps.back() != result_.steps))
      record_frame(result_.steps);
    result_.face_max_stretch.assign(input_faces_, 1.0);
    for (std::size_t t = 0; t < nt; ++t) {
      double& f = result_.face_max_stretch[source_face_[t]];
      f = std::max(f, result_.simulation_face_max_stretch[t]);
    }
    return std::move(result_);
  }

  void set_input_faces(std::size_t count) { input_faces_ = count; }

 private:
  void build_system() {
    const ShellOperators ops = build_shell_operators(*mesh_);
    double total_area = 0;
    for (double a : ops.vertex_area_mm2) total_area += a;
    if (!(total_area > 0) || ops.mean_edge_mm <= 0)
      throw InvalidMesh("the mold piece has zero area; give at least one non-degenerate face");
    const double mean_area = total_area / n_;
    const double edge_sq = ops.mean_edge_mm * ops.mean_edge_mm;
    const double diagonal_sq = diagonal_ * diagonal_;
    mass_.resize(n_);
    for (std::size_t i = 0; i < n_; ++i)
      mass_[i] = std::max(ops.vertex_area_mm2[i], 1e-6 * mean_area) / mean_area;

    std::vector<Eigen::Triplet<double>> triplets;
    for (std::size_t i = 0; i < n_; ++i)
      triplets.emplace_back(i, i, mass_[i] * (1 + options_.contact_stiffness));

    // In-plane strain: w_t ‖F(x) − R‖², F(x) = Σ_k x_k c_kᵀ.
    const std::size_t nt = mesh_->triangles.size();
    rest_.resize(nt);
    rotations_.resize(nt);
    step_stretch_.resize(nt);
    strain_weight_.resize(nt);
    coefficients_.resize(nt);
    for (std::size_t t = 0; t < nt; ++t) {
      const Triangle& tri = mesh_->triangles[t];
      rest_[t] = triangle_rest(mesh_->positions[tri[0]], mesh_->positions[tri[1]],
                               mesh_->positions[tri[2]]);
      const Eigen::Matrix2d& dmi = rest_[t].inverse_edges;
      std::array<Eigen::Vector2d, 3>& c = coefficients_[t];
      c[1] = dmi.row(0).transpose();
      c[2] = dmi.row(1).transpose();
      c[0] = -(c[1] + c[2]);
      strain_weight_[t] = options_.strain_stiffness * rest_[t].area_mm2 / mean_area * diagonal_sq;
      for (int k = 0; k < 3; ++k)
        for (int l = 0; l < 3; ++l)
          triplets.emplace_back(tri[k], tri[l], strain_weight_[t] * c[k].dot(c[l]));
    }

    // Bending: the mean-curvature vector (L x)_i / A_i keeps its rest length (inner vertices).
    if (options_.bending_stiffness > 0) {
      for (std::size_t i = 0; i < n_; ++i) {
        if (ops.border_vertex[i] || ops.vertex_area_mm2[i] <= 0) continue;
        BendingRow row;
        row.vertex = static_cast<std::uint32_t>(i);
        for (Eigen::SparseMatrix<double>::InnerIterator it(ops.laplacian, i); it; ++it)
          row.entries.emplace_back(static_cast<std::uint32_t>(it.row()),
                                   it.value() / ops.vertex_area_mm2[i]);
        Eigen::Vector3d rest_vector = Eigen::Vector3d::Zero();
        for (const auto& [j, w] : row.entries) rest_vector += w * mesh_->positions[j];
        row.rest_length = rest_vector.norm();
        row.weight = options_.bending_stiffness * options_.strain_stiffness *
                     ops.vertex_area_mm2[i] / mean_area * diagonal_sq * edge_sq;
        for (const auto& [j, wj] : row.entries)
          for (const auto& [k, wk] : row.entries) triplets.emplace_back(j, k, row.weight * wj * wk);
        bending_.push_back(std::move(row));
      }
    }
    bending_targets_.resize(bending_.size());
    Eigen::SparseMatrix<double> system(n_, n_);
    system.setFromTriplets(triplets.begin(), triplets.end());
    if (!solver_.compute(system))
      throw SolverFailed(
          "projective dynamics: the system matrix of the mold piece could not be factorised");
  }

  void reset_to_rest() {
    x_.resize(n_, 3);
    for (std::size_t i = 0; i < n_; ++i) x_.row(i) = mesh_->positions[i].transpose();
    velocity_ = Positions::Zero(n_, 3);
  }

  // The seed's moving forces for the field `phi` (0 on the level they start from, growing towards
  // the pulled set) and its unit face gradient: the isoline pairs and the inner set V_k, placed on
  // the rest shape.
  void build_moving_forces(const std::vector<double>& phi,
                           const std::vector<Eigen::Vector3d>& face_gradient) {
    inner_.clear();
    pairs_.clear();
    reset_to_rest();
    const double phi_max = *std::max_element(phi.begin(), phi.end());
    if (!(phi_max > 0)) return;
    // Inner set V_k: the `inner_fraction` of vertices farthest from the border.
    std::vector<double> sorted = phi;
    const std::size_t cut =
        std::min(n_ - 1, static_cast<std::size_t>((1 - options_.inner_fraction) * n_));
    std::nth_element(sorted.begin(), sorted.begin() + cut, sorted.end());
    const double threshold = sorted[cut];
    for (std::size_t i = 0; i < n_; ++i)
      if (phi[i] >= threshold && phi[i] > 0)
        inner_.emplace_back(
            static_cast<std::uint32_t>(i),
            phi_max > threshold ? (phi[i] - threshold) / (phi_max - threshold) : 1.0);

    // Unit gradient at vertices (area-weighted mean of the faces around them).
    std::vector<Eigen::Vector3d> grad(n_, Eigen::Vector3d::Zero());
    for (std::size_t f = 0; f < mesh_->triangles.size(); ++f)
      for (std::uint32_t v : mesh_->triangles[f]) grad[v] += rest_[f].area_mm2 * face_gradient[f];
    for (Eigen::Vector3d& g : grad)
      if (g.norm() > 0) g.normalize();

    // Isolines l_0 (the border) and l_k at k·spacing; at least two inner isolines on small pieces.
    double spacing = options_.isoline_spacing * diagonal_;
    if (phi_max < 2 * spacing) spacing = phi_max / 3.0;
    isoline_spacing_mm_ = spacing;
    constexpr std::size_t kMaxSamples = 128;
    std::vector<std::vector<EdgePoint>> levels;
    {
      std::vector<EdgePoint> border;
      for (std::size_t i = 0; i < n_; ++i)
        if (phi[i] == 0 && grad[i].norm() > 0)
          border.push_back({static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(i), 0});
      levels.push_back(std::move(border));
    }
    std::map<std::uint64_t, std::pair<std::uint32_t, std::uint32_t>> edges;
    for (const Triangle& t : mesh_->triangles)
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t a = std::min(t[k], t[(k + 1) % 3]), b = std::max(t[k], t[(k + 1) % 3]);
        edges.emplace((static_cast<std::uint64_t>(a) << 32) | b, std::make_pair(a, b));
      }
    for (double level = spacing; level < phi_max; level += spacing) {
      std::vector<EdgePoint> points;
      for (const auto& [key, e] : edges) {
        const double pa = phi[e.first], pb = phi[e.second];
        if ((pa < level) == (pb < level) || pa == pb) continue;
        points.push_back({e.first, e.second, (level - pa) / (pb - pa)});
      }
      levels.push_back(std::move(points));
    }
    for (std::vector<EdgePoint>& l : levels)
      if (l.size() > kMaxSamples) {
        std::vector<EdgePoint> kept;
        for (std::size_t i = 0; i < kMaxSamples; ++i) kept.push_back(l[i * l.size() / kMaxSamples]);
        l = std::move(kept);
      }
    // Pair every point of l_i with the point of l_{i+1} closest to the ray along the gradient.
    for (std::size_t k = 0; k + 1 < levels.size(); ++k) {
      for (const EdgePoint& p : levels[k]) {
        const Eigen::Vector3d pos = p.at(x_);
        const Eigen::Vector3d g = ((1 - p.t) * grad[p.a] + p.t * grad[p.b]).normalized();
        double best = std::numeric_limits<double>::infinity();
        const EdgePoint* match = nullptr;
        for (const EdgePoint& q : levels[k + 1]) {
          const Eigen::Vector3d d = q.at(x_) - pos;
          const double along = d.dot(g);
          if (along <= 0) continue;
          const double score = d.squaredNorm() - along * along + 0.01 * along * along;
          if (score < best) {
            best = score;
            match = &q;
          }
        }
        if (match) pairs_.emplace_back(p, *match);
      }
    }
    if (pairs_.size() < 3) inner_.clear();
  }

  void update_contact_planes() {
    const double band = 1.5 * cast_.grid_cell_mm();
    for_each_index(n_, [&](std::size_t i) {
      const Eigen::Vector3d p = x_.row(i).transpose();
      ContactPlane& plane = planes_[i];
      plane.active = plane.near = false;
      const double d = cast_.grid_signed_distance_mm(p);
      plane.signed_distance_mm = d;
      if (d > band) return;
      const CastSurfacePoint c = cast_.closest_point(p, std::abs(d) + cast_.grid_cell_mm());
      plane.near = true;
      plane.active = options_.contact;
      plane.point = c.point;
      plane.normal = c.normal;
      plane.signed_distance_mm = c.signed_distance_mm;
    });
  }

  void accelerations(Positions& a) const {
    a.setZero(n_, 3);
    const double reach = diagonal_ / 3.0;
    const double detach = options_.detach_acceleration * diagonal_;
    for (std::size_t i = 0; i < n_; ++i) {
      const ContactPlane& plane = planes_[i];
      const double d = std::max(0.0, plane.signed_distance_mm);
      if (d >= reach) continue;
      Eigen::Vector3d dir =
          plane.near ? plane.normal : cast_.grid_distance_gradient(x_.row(i).transpose());
      if (dir.norm() <= 0) continue;
      a.row(i) += (detach * (1 - d / reach) * dir.normalized()).transpose();
    }
    if (inner_.empty()) return;
    std::vector<Eigen::Vector3d> from, to;
    from.reserve(pairs_.size());
    to.reserve(pairs_.size());
    for (const auto& [p, q] : pairs_) {
      from.push_back(p.at(x_));
      to.push_back(q.at(x_));
    }
    const RigidMotion tau = kabsch(from, to);
    const double move = options_.move_acceleration * diagonal_;
    for (const auto& [v, weight] : inner_) {
      const Eigen::Vector3d x = x_.row(v).transpose();
      // τ moves one isoline onto the next, so |τ(x) − x| ≈ spacing where the piece has to travel
      // and ≈ 0 on a flat piece: the pull is scaled by it (up to full strength at one spacing).
      const Eigen::Vector3d d = (tau.apply(x) - x) / isoline_spacing_mm_;
      const double length = d.norm();
      if (length <= 1e-12) continue;
      a.row(v) += (move * weight * std::min(1.0, length) / length * d).transpose();
    }
  }

  void advance() {
    update_contact_planes();
    Positions a;
    accelerations(a);
    const Positions inertia = x_ + (1 - options_.velocity_damping) * velocity_ + a;
    Positions& q = q_;
    Positions& rhs = rhs_;
    q = inertia;
    rhs.resize(n_, 3);
    for (int it = 0; it < options_.iterations_per_step; ++it) {
      // Local step: project every constraint; global step: one prefactored solve.
      for_each_index(n_, [&](std::size_t i) {
        Eigen::Vector3d target = q.row(i).transpose();
        const ContactPlane& plane = planes_[i];
        if (plane.active) {
          const double depth = plane.normal.dot(target - plane.point);
          if (depth < 0) target -= depth * plane.normal;
        }
        rhs.row(i) = mass_[i] * (inertia.row(i) + options_.contact_stiffness * target.transpose());
      });
      for_each_index(mesh_->triangles.size(), [&](std::size_t t) {
        const Triangle& tri = mesh_->triangles[t];
        rotations_[t] = closest_rotation(deformation_gradient(rest_[t], q.row(tri[0]).transpose(),
                                                              q.row(tri[1]).transpose(),
                                                              q.row(tri[2]).transpose()));
      });
      for (std::size_t t = 0; t < mesh_->triangles.size(); ++t) {
        const Triangle& tri = mesh_->triangles[t];
        for (int k = 0; k < 3; ++k)
          rhs.row(tri[k]) += strain_weight_[t] * (rotations_[t] * coefficients_[t][k]).transpose();
      }
      for_each_index(bending_.size(), [&](std::size_t b) {
        const BendingRow& row = bending_[b];
        Eigen::Vector3d current = Eigen::Vector3d::Zero();
        for (const auto& [j, w] : row.entries) current += w * q.row(j).transpose();
        const double len = current.norm();
        bending_targets_[b] =
            len > 1e-12 ? Eigen::Vector3d(current * (row.rest_length / len)) : current;
      });
      for (std::size_t b = 0; b < bending_.size(); ++b)
        for (const auto& [j, w] : bending_[b].entries)
          rhs.row(j) += bending_[b].weight * w * bending_targets_[b].transpose();
      solver_.solve(rhs, q, solve_work_);
    }
    // Hard contact: whatever the solve left below a contact plane goes back onto it.
    for (std::size_t i = 0; i < n_; ++i) {
      const ContactPlane& plane = planes_[i];
      if (!plane.active) continue;
      const Eigen::Vector3d p = q.row(i).transpose();
      const double depth = plane.normal.dot(p - plane.point);
      if (depth < 0) q.row(i) = (p - depth * plane.normal).transpose();
    }
    velocity_ = q - x_;
    x_ = q;
  }

  double measure_stretch() {
    for_each_index(mesh_->triangles.size(), [&](std::size_t t) {
      const Triangle& tri = mesh_->triangles[t];
      step_stretch_[t] = max_principal_stretch(
          deformation_gradient(rest_[t], x_.row(tri[0]).transpose(), x_.row(tri[1]).transpose(),
                               x_.row(tri[2]).transpose()));
    });
    double step_max = 1.0;
    for (std::size_t t = 0; t < mesh_->triangles.size(); ++t) {
      double& m = result_.simulation_face_max_stretch[t];
      m = std::max(m, step_stretch_[t]);
      step_max = std::max(step_max, step_stretch_[t]);
    }
    result_.max_principal_stretch = std::max(result_.max_principal_stretch, step_max);
    return result_.max_principal_stretch;
  }

  // Every kRestWindow steps: the piece cannot leave the cast's box before the step limit when it
  // is not speeding up and, at the largest speed any vertex had over the window, the remaining
  // steps do not carry the vertex deepest inside the box out of it (a piece come to rest on the
  // cast: the step limit would only repeat its state).
  bool cannot_leave_in_time(int step) {
    double moved = 0;
    for (std::size_t i = 0; i < n_; ++i)
      moved = std::max(moved, (x_.row(i) - checkpoint_.row(i)).norm());
    checkpoint_ = x_;
    const double speed = moved / kRestWindow;
    const bool slowing = speed <= window_speed_mm_per_step_;
    window_speed_mm_per_step_ = speed;
    if (!slowing) return false;
    const OrientedBox& box = cast_.oriented_box();
    double deepest = 0;
    for (std::size_t i = 0; i < n_; ++i) {
      const Eigen::Vector3d local = box.axes.transpose() * (x_.row(i).transpose() - box.centre);
      deepest = std::max(deepest, (box.half_extent_mm - local.cwiseAbs()).minCoeff());
    }
    return speed * (options_.max_steps - step) < deepest;
  }

  // The piece is off when it no longer meets the cast's oriented box and does not enclose it
  // (some ray from the box centre escapes without crossing the piece).
  bool free_of_cast() const {
    const OrientedBox& box = cast_.oriented_box();
    for (std::size_t i = 0; i < n_; ++i)
      if (box.contains(x_.row(i).transpose())) return false;
    for (const Triangle& t : mesh_->triangles)
      if (box.intersects_triangle(x_.row(t[0]).transpose(), x_.row(t[1]).transpose(),
                                  x_.row(t[2]).transpose()))
        return false;
    for (int sx = -1; sx <= 1; ++sx)
      for (int sy = -1; sy <= 1; ++sy)
        for (int sz = -1; sz <= 1; ++sz) {
          const int nonzero = (sx != 0) + (sy != 0) + (sz != 0);
          if (nonzero != 1 && nonzero != 3) continue;
          const Eigen::Vector3d dir = box.axes * Eigen::Vector3d(sx, sy, sz);
          bool hit = false;
          for (const Triangle& t : mesh_->triangles)
            if (ray_hits_triangle(box.centre, dir, x_.row(t[0]).transpose(),
                                  x_.row(t[1]).transpose(), x_.row(t[2]).transpose())) {
              hit = true;
              break;
            }
          if (!hit) return true;
        }
    return false;
  }

  void record_frame(int step) {
    std::vector<Eigen::Vector3d> frame(n_);
    for (std::size_t i = 0; i < n_; ++i) frame[i] = x_.row(i).transpose();
    result_.frames.push_back(std::move(frame));
    result_.frame_steps.push_back(step);
  }

  struct BendingRow {
    std::uint32_t vertex = 0;
    std::vector<std::pair<std::uint32_t, double>> entries;
    double rest_length = 0;
    double weight = 0;
  };

  const ExtractionCast& cast_;
  const ExtractionOptions& options_;
  const double diagonal_;
  double isoline_spacing_mm_ = 1;
  ExtractionResult result_;
  IndexedMesh mesh_storage_;                // the remeshed piece at rest
  std::vector<std::uint32_t> source_face_;  // input face of every simulation triangle
  std::vector<double> border_distance_;     // geodesic distance from the border (empty: closed)
  const IndexedMesh* mesh_ = nullptr;
  std::size_t n_ = 0;
  std::size_t input_faces_ = 0;
  Positions x_, velocity_;
  std::vector<double> mass_;
  std::vector<TriangleRest> rest_;
  std::vector<double> strain_weight_;
  std::vector<std::array<Eigen::Vector2d, 3>> coefficients_;
  std::vector<Eigen::Matrix<double, 3, 2>> rotations_;  // local step: closest rotation per triangle
  std::vector<double> step_stretch_;                    // stretch of every triangle this step
  std::vector<Eigen::Vector3d> bending_targets_;        // local step: projected curvature vectors
  std::vector<BendingRow> bending_;
  Ldlt3Solver solver_;
  static constexpr int kRestWindow = 20;  // steps between two checks of cannot_leave_in_time()
  Positions checkpoint_;                  // positions at the last check
  double window_speed_mm_per_step_ = 0;   // largest vertex speed over the last window, mm/step
  Positions q_, rhs_;                     // advance(): positions being solved for, right-hand side
  std::vector<double> solve_work_;        // advance(): the solver's scratch
  std::vector<std::pair<EdgePoint, EdgePoint>> pairs_;
  std::vector<std::pair<std::uint32_t, double>> inner_;
  std::vector<ContactPlane> planes_;
};

// A peel's result is kept over the best so far when it came off with less stretch, or when the
// best is still stuck on the cast and the peel at least moved it (it then ends aborted: over the
// stretch asked for, which a caller with a higher limit may try again).
bool better_than(const ExtractionResult& peel, const ExtractionResult& best) {
  if (peel.extracted())
    return !best.extracted() || peel.max_principal_stretch < best.max_principal_stretch;
  return best.status == ExtractionStatus::kInfeasible && peel.status == ExtractionStatus::kAborted;
}

// The extraction search: the seed's pull stalled, so the piece is peeled from each of its
// extremities in turn, on the same remesh and factorised system; a start after one that freed the
// piece aborts once it stretches more.
void search_extremities(ExtractionSimulation& simulation, const ExtractionOptions& options,
                        ExtractionResult& best) {
  const auto tips = simulation.extremities(options.extremity_starts);
  int tried = 1;
  for (std::size_t k = 0; k < tips.size(); ++k) {
    simulation.use_peel(tips[k].second);
    const double abort = best.extracted()
                             ? std::min(options.abort_stretch, best.max_principal_stretch)
                             : options.abort_stretch;
    ExtractionResult peel = simulation.run(abort);
    ++tried;
    if (better_than(peel, best)) {
      peel.start = static_cast<int>(k) + 1;
      peel.start_point_mm = simulation.rest_position(tips[k].first);
      best = std::move(peel);
    }
  }
  best.starts_tried = tried;
}

}  // namespace

std::string extraction_start_name(int start) {
  return start <= 0 ? "border" : "extremity " + std::to_string(start);
}

const char* extraction_status_name(ExtractionStatus status) {
  switch (status) {
    case ExtractionStatus::kExtracted:
      return "extracted";
    case ExtractionStatus::kInfeasible:
      return "infeasible";
    case ExtractionStatus::kAborted:
      return "aborted";
  }
  return "unknown";
}

ExtractionResult simulate_extraction(const ExtractionCast& cast, const IndexedMesh& piece,
                                     const ExtractionOptions& options) {
  validate(options);
  if (piece.triangles.empty()) throw InvalidMesh("the mold piece has no faces");
  for (std::size_t f = 0; f < piece.triangles.size(); ++f)
    for (std::uint32_t v : piece.triangles[f])
      if (v >= piece.positions.size())
        throw InvalidMesh("mold piece face " + std::to_string(f) + " uses vertex " +
                          std::to_string(v) + ", beyond its " +
                          std::to_string(piece.positions.size()) + " vertices");
  ExtractionSimulation simulation(cast, piece, options);
  simulation.set_input_faces(piece.triangles.size());
  ExtractionResult best = simulation.run(options.abort_stretch);
  if (best.status == ExtractionStatus::kInfeasible && options.extremity_starts > 0)
    search_extremities(simulation, options, best);
  simulation.hand_over_mesh(best);
  return best;
}

}  // namespace flexcast
