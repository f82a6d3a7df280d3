#include "planner/repair/repair_mesh.h"

#include <algorithm>
#include <cmath>

#include "planner/repair/component_filter.h"
#include "planner/repair/face_adjacency.h"
#include "planner/repair/local_rebuild.h"
#include "planner/repair/mesh_cleanup.h"
#include "planner/repair/needle_removal.h"
#include "planner/repair/surface_rebuild.h"
#include "planner/text_format.h"

namespace flexcast {
namespace {

using namespace repair;

constexpr std::uint8_t kFromInput = 1;  // face flag: an input face (not a patch)
constexpr std::uint8_t kValid = 2;      // face flag: an input face that was valid

// Input faces that were sound: no intersection, some area, not on an edge of three faces.
std::vector<std::uint8_t> valid_input_faces(const IndexedMesh& mesh) {
  std::vector<std::uint8_t> flags = faces_in_conflict(mesh);
  const FaceAdjacency adjacency = build_face_adjacency(mesh);
  for (std::size_t f = 0; f < flags.size(); ++f) {
    bool sound = !flags[f];
    for (int k = 0; k < 3; ++k) sound &= adjacency.uses[3 * f + k] <= 2;
    flags[f] = sound ? kFromInput | kValid : kFromInput;
  }
  return flags;
}

class Repairer {
 public:
  Repairer(const IndexedMesh& input, const RepairOptions& options) : input_(input), o_(options) {}

  RepairResult run() {
    r_.before = run_mesh_check(input_);
    if (r_.before.valid() && r_.before.needle_faces == 0 && !o_.force_rebuild) return unchanged();
    r_.changed = true;
    mesh_ = input_;
    input_flags_ = valid_input_faces(input_);
    flags_ = input_flags_;
    if (!local_fixes()) return finish();
    const MeshCheckResult local = run_mesh_check(mesh_);
    if (local.valid() && !o_.force_rebuild) {
      remove_needles(&flags_);
      measure(input_, input_flags_, &flags_);
    } else if (!o_.force_rebuild && only_self_intersections(local) && cut_and_patch()) {
      remove_needles(&flags_);
      measure(input_, input_flags_, &flags_);
    } else if (rebuild(local)) {
      remove_needles(nullptr);
      measure(work_, work_flags_, nullptr);
    }
    return finish();
  }

 private:
  RepairResult unchanged() {
    r_.mesh = input_;
    r_.after = r_.before;
    r_.repaired = true;
    return std::move(r_);
  }

  void change(const std::string& key, std::size_t count, const std::string& message) {
    if (count) r_.changes.push_back({key, count, message});
  }

  bool local_fixes() {
    const std::size_t welded = weld_exact_duplicates_in_place(mesh_);
    change("welded_vertices", welded,
           std::to_string(welded) + " vertices at the same position welded");
    const BadFaces bad = remove_bad_faces_in_place(mesh_, &flags_);
    change("degenerate_faces_removed", bad.repeated_corner,
           std::to_string(bad.repeated_corner) + " faces with a repeated corner removed");
    change("duplicate_faces_removed", bad.duplicates,
           std::to_string(bad.duplicates) + " duplicate faces removed");
    const std::size_t split = split_non_manifold_vertices_in_place(mesh_);
    change("non_manifold_split", split,
           std::to_string(split) + " non-manifold vertices split into one vertex per fan of faces");
    drop_debris();
    const Orientation orientation = orient_consistently_in_place(mesh_);
    change(
        "faces_reoriented", orientation.flipped_faces,
        std::to_string(orientation.flipped_faces) + " faces turned to agree with their neighbours");
    if (!close_holes()) return false;
    const std::size_t inverted = turn_outward_in_place(mesh_);
    change("pieces_turned_outward", inverted,
           std::to_string(inverted) + " inward-facing pieces turned outward");
    return true;
  }

  void drop_debris() {
    if (o_.keep_components) return;
    const DebrisReport debris = drop_debris_in_place(mesh_, o_.debris_volume_fraction, &flags_);
    change("debris_dropped", debris.dropped,
           std::to_string(debris.dropped) + " loose pieces dropped (" +
               std::to_string(debris.dropped_faces) + " faces, " +
               format_number(debris.dropped_volume_ml) + " ml; under " +
               format_number(100 * o_.debris_volume_fraction) + " % of the main piece's " +
               format_number(debris.largest_volume_ml) + " ml)");
  }

  bool close_holes() {
    HoleFillOptions options;
    options.max_area_fraction = o_.max_hole_area_fraction;
    const HoleFillResult filled = fill_holes_in_place(mesh_, &flags_, options);
    r_.holes = filled.holes;
    if (filled.failure.find("too large") != std::string::npos) {
      r_.failure = filled.failure;
      return false;
    }
    hole_failure_ = filled.failure;
    double area = 0;
    for (const HoleReport& h : filled.holes) area += h.area_mm2;
    change("holes_closed", filled.failure.empty() ? filled.holes.size() : 0,
           std::to_string(filled.holes.size()) + " holes closed with " +
               std::to_string(filled.added_faces) + " faces (" + format_number(area) +
               " mm2 of patch)");
    return true;
  }

  static bool only_self_intersections(const MeshCheckResult& check) {
    return std::all_of(check.errors.begin(), check.errors.end(),
                       [](const CheckFinding& e) { return e.key == "self_intersections"; });
  }

  // Cuts the intersecting faces out with a ring around them and patches the holes, keeping the
  // valid input's own triangles elsewhere; false (mesh untouched) when that does not give one
  // closed solid free of intersections, and the caller rebuilds from the level set.
  bool cut_and_patch() {
    IndexedMesh cut_mesh = mesh_;
    std::vector<std::uint8_t> cut_flags = flags_;
    const LocalRebuildResult cut = cut_and_patch_conflicts(cut_mesh, cut_flags);
    if (!cut.ok) return false;
    // A cut that moves more than 1 % of the volume (issue 20's limit) took out a real part of the
    // shape, not a fold: the level set does better there.
    const MeshCheckResult cut_check = run_mesh_check(cut_mesh);
    const double volume_before =
        run_mesh_check(mesh_, {.find_self_intersections = false}).volume_ml;
    if (!cut_check.valid() ||
        std::fabs(cut_check.volume_ml - volume_before) > 0.01 * std::fabs(volume_before))
      return false;
    mesh_ = std::move(cut_mesh);
    flags_ = std::move(cut_flags);
    // The patches replace invalid faces (and a ring of valid ones): how far from the input
    // surface they lie, said here because the deviation bound counts the valid input only.
    std::vector<std::uint8_t> patch(flags_.size());
    for (std::size_t f = 0; f < patch.size(); ++f) patch[f] = (flags_[f] & kFromInput) == 0;
    const Deviation patch_deviation =
        measure_deviation(mesh_, input_, std::vector<std::uint8_t>(input_.triangles.size(), 1),
                          &patch, 100 * o_.max_deviation_mm);
    r_.faces_cut = cut.faces_cut;
    r_.patch_deviation_mm = patch_deviation.max_mm;
    change("intersections_cut", cut.faces_cut,
           std::to_string(cut.faces_cut) + " faces around the self-intersections cut out (" +
               std::to_string(cut.rounds) + " rounds) and " + std::to_string(cut.holes_closed) +
               " holes patched with " + std::to_string(cut.patch_faces) + " faces (within " +
               format_number(patch_deviation.max_mm) +
               " mm of the input surface); every other face is the input's own");
    return true;
  }

  // The larger of twice the bound and 1/400 of the size, coarsened until the contour (about two
  // faces per voxel of surface) stays under 20 times the face budget (at least 200K faces) and the
  // band under max_voxels.
  double choose_voxel_mm(std::size_t target_faces) const {
    if (o_.voxel_mm > 0) return o_.voxel_mm;
    const double largest = bounding_box(mesh_).size().maxCoeff();
    double area = 0;
    for (const Triangle& t : mesh_.triangles)
      area += 0.5 * (mesh_.positions[t[1]] - mesh_.positions[t[0]])
                        .cross(mesh_.positions[t[2]] - mesh_.positions[t[0]])
                        .norm();
    const double contour_faces = std::max(20.0 * static_cast<double>(target_faces), 200000.0);
    double h =
        std::max({2 * o_.max_deviation_mm, largest / 400, std::sqrt(2 * area / contour_faces)});
    while (6 * area / (h * h) > static_cast<double>(o_.max_voxels))
      h *= 1.25;  // 6 voxels across the band
    return h;
  }

  bool rebuild(const MeshCheckResult& local) {
    work_ = mesh_;
    work_flags_.resize(flags_.size());
    for (std::size_t f = 0; f < flags_.size(); ++f) work_flags_[f] = flags_[f] & kValid;
    RebuildOptions options;
    options.target_faces = o_.face_budget ? o_.face_budget : input_.triangles.size();
    options.voxel_mm = r_.voxel_mm = choose_voxel_mm(options.target_faces);
    options.tolerance_mm = o_.max_deviation_mm;
    options.crumb_volume_fraction = o_.keep_components ? 1e-6 : o_.debris_volume_fraction;
    RebuildResult rebuilt = rebuild_surface(work_, work_flags_, options);
    r_.rebuilt = true;
    std::string why;
    for (const CheckFinding& e : local.errors) why += (why.empty() ? "" : ", ") + e.key;
    if (!hole_failure_.empty()) why += (why.empty() ? "" : ", ") + hole_failure_;
    change("rebuilt", rebuilt.mesh.triangles.size(),
           "surface rebuilt from its level set (voxel " + format_number(r_.voxel_mm) + " mm; " +
               (why.empty() ? "asked for" : "left after local fixes: " + why) +
               "): " + std::to_string(rebuilt.contour_faces) + " contour faces, " +
               std::to_string(rebuilt.snapped_vertices) + " vertices snapped onto the input, " +
               (rebuilt.decimated ? "decimated to " : "kept at ") +
               std::to_string(rebuilt.mesh.triangles.size()) + " faces");
    change("crumbs_dropped", rebuilt.crumbs_dropped,
           std::to_string(rebuilt.crumbs_dropped) + " crumbs of the rebuild dropped");
    mesh_ = std::move(rebuilt.mesh);
    if (rebuilt.pieces > 1) {
      r_.failure = "the surface is " + std::to_string(rebuilt.pieces) +
                   " separate solids of substantial volume even after uniting what touches; a mold "
                   "needs one: "
                   "join them in a modelling tool (or, without --keep-components, pieces under " +
                   format_number(100 * o_.debris_volume_fraction) +
                   " % of the largest are dropped)";
      return false;
    }
    return true;
  }

  void remove_needles(std::vector<std::uint8_t>* flags) {
    IndexedMesh before = mesh_;
    std::vector<std::uint8_t> flags_before = flags ? *flags : std::vector<std::uint8_t>{};
    const NeedleResult needles = remove_needles_in_place(mesh_, flags, {});
    const std::vector<std::uint8_t> conflict = faces_in_conflict(mesh_);
    if (std::find(conflict.begin(), conflict.end(), 1) != conflict.end()) {
      mesh_ = std::move(before);  // a collapse made faces meet: keep the mesh without this pass
      if (flags) *flags = std::move(flags_before);
      return;
    }
    change("needles_removed", needles.collapsed + needles.flipped,
           std::to_string(needles.collapsed) + " short edges collapsed and " +
               std::to_string(needles.flipped) +
               " long edges flipped to remove needle and zero-area triangles");
  }

  void measure(const IndexedMesh& reference, const std::vector<std::uint8_t>& reference_flags,
               const std::vector<std::uint8_t>* sample_flags) {
    std::vector<std::uint8_t> valid(reference_flags.size());
    for (std::size_t f = 0; f < valid.size(); ++f) valid[f] = (reference_flags[f] & kValid) != 0;
    std::vector<std::uint8_t> sampled;
    if (sample_flags) {
      sampled.resize(sample_flags->size());
      for (std::size_t f = 0; f < sampled.size(); ++f)
        sampled[f] = ((*sample_flags)[f] & kFromInput) != 0;
    }
    const double cap = std::max(10 * o_.max_deviation_mm, 4 * r_.voxel_mm);
    r_.deviation =
        measure_deviation(mesh_, reference, valid, sample_flags ? &sampled : nullptr, cap);
    r_.deviation_within_bound = r_.deviation.max_mm <= o_.max_deviation_mm;
  }

  RepairResult finish() {
    r_.mesh = std::move(mesh_);
    r_.after = run_mesh_check(r_.mesh);
    r_.repaired = r_.failure.empty() && r_.after.valid();
    if (r_.failure.empty() && !r_.after.valid()) {
      r_.failure = "the result still has defects:";
      for (const CheckFinding& e : r_.after.errors) r_.failure += " " + e.message + ";";
    }
    return std::move(r_);
  }

  const IndexedMesh& input_;
  const RepairOptions& o_;
  RepairResult r_;
  IndexedMesh mesh_, work_;
  std::vector<std::uint8_t> input_flags_, flags_, work_flags_;
  std::string hole_failure_;
};

}  // namespace

RepairResult repair_mesh(const IndexedMesh& mesh_mm, const RepairOptions& options) {
  return Repairer(mesh_mm, options).run();
}

}  // namespace flexcast
