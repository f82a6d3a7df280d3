#include "planner/unfolder/layout_verification.h"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <limits>
#include <map>
#include <numeric>
#include <optional>

#include "planner/errors.h"
#include "planner/extraction/labelled_remesh.h"
#include "planner/mesh/disjoint_sets.h"
#include "planner/text_format.h"
#include "planner/unfolder/simulation_proxy.h"

namespace flexcast {
namespace {

constexpr double kStuck = std::numeric_limits<double>::infinity();

/// The remesh with its patch borders matched to the layout's polylines.
struct EmbeddedLayout {
  LabelledRemesh remesh;
  CutGraph graph;                            // the remesh's patch borders
  std::vector<std::uint32_t> full_polyline;  // layout polyline of every remesh polyline
};

std::optional<EmbeddedLayout> embed_layout(const IndexedMesh& mesh_mm,
                                           const std::vector<std::int32_t>& patch_of_face,
                                           const CutGraph& graph, const ExtractionCast& cast,
                                           double edge_mm, const BorderProjection& cut_curves,
                                           std::string& why_not) {
  EmbeddedLayout e;
  LabelledRemeshOptions o;
  o.target_edge_mm = edge_mm;
  e.remesh = remesh_keeping_labels(
      mesh_mm, patch_of_face,
      [&cast, edge_mm](const Eigen::Vector3d& p) {
        return cast.closest_point(p, 2 * edge_mm).point;
      },
      o, cut_curves);
  e.graph = build_cut_graph(e.remesh.mesh, e.remesh.labels);
  const auto full_end = [](std::uint32_t v) -> std::int64_t { return v; };
  const auto remesh_end = [&e](std::uint32_t v) -> std::int64_t {
    return e.remesh.source_vertex[v];
  };
  std::vector<bool> taken;
  std::optional<std::vector<std::uint32_t>> matched =
      match_polylines(mesh_mm, graph, full_end, e.remesh.mesh, e.graph, remesh_end, taken, why_not);
  if (!matched) return std::nullopt;
  for (std::uint32_t k = 0; k < taken.size(); ++k)
    if (!taken[k]) {
      why_not = "the cut between patches " + std::to_string(graph.polylines[k].patches[0]) +
                " and " + std::to_string(graph.polylines[k].patches[1]) + " vanished";
      return std::nullopt;
    }
  e.full_polyline = std::move(*matched);
  return e;
}

/// What the Unfolder recorded for a piece: its stretch and whether the gentle pull freed it.
struct PieceRecord {
  double optimised_stretch = 1;
  bool gentle = false;
};

/// A piece's verification: its stretch on the remesh and the pull that gave it.
struct Verdict {
  double stretch = kStuck;
  bool gentle = false;
};

class Verifier {
 public:
  Verifier(const std::vector<std::int32_t>& patch_of_face, const CutGraph& graph,
           const UnfoldResult& optimised, const EmbeddedLayout& embedded,
           const PieceEvaluator& standard, const PieceEvaluator& gentle,
           const VerificationOptions& options)
      : patch_of_face_(patch_of_face),
        graph_(graph),
        optimised_(optimised),
        embedded_(embedded),
        standard_(standard),
        gentle_(gentle),
        o_(options),
        undone_(optimised.removals.size(), false) {
    for (std::int32_t p : patch_of_face) patch_index_.emplace(p, 0);
    std::uint32_t next = 0;
    for (auto& [patch, index] : patch_index_) index = next++;
    optimised_kept_.assign(graph.polylines.size(), false);
    for (std::uint32_t k : optimised.kept_polylines) optimised_kept_[k] = true;
    compute_pieces();
    for (std::size_t f = 0; f < patch_of_face.size(); ++f) {
      const std::uint32_t piece = piece_of_patch(patch_of_face[f]);
      const auto p = static_cast<std::size_t>(optimised.piece_of_face[f]);
      records_.emplace(
          patches_of_piece_[piece],
          PieceRecord{p < optimised.piece_max_stretch.size() ? optimised.piece_max_stretch[p] : 1.0,
                      p < optimised.piece_gentle.size() && optimised.piece_gentle[p]});
    }
  }

  VerificationResult run() {
    VerificationResult out;
    tbb::task_arena arena(o_.threads > 0 ? o_.threads : tbb::task_arena::automatic);
    for (;;) {
      arena.execute([&] { verify_new_pieces(out); });
      if (!o_.restore_cuts || !undo_on_failing_pieces(out)) break;
    }
    finish(out);
    return out;
  }

 private:
  std::uint32_t piece_of_patch(std::int32_t patch) const {
    return piece_of_patch_[patch_index_.at(patch)];
  }

  // Pieces: patches joined across every removal not undone, numbered by their first face.
  void compute_pieces() {
    DisjointSets sets(patch_index_.size());
    removed_.assign(graph_.polylines.size(), false);
    restored_.assign(graph_.polylines.size(), false);
    for (std::size_t i = 0; i < optimised_.removals.size(); ++i) {
      const std::uint32_t k = optimised_.removals[i].polyline;
      restored_[k] = undone_[i];
      if (undone_[i]) continue;
      removed_[k] = true;
      sets.unite(patch_index_.at(graph_.polylines[k].patches[0]),
                 patch_index_.at(graph_.polylines[k].patches[1]));
    }
    std::vector<std::int64_t> piece_of_root(patch_index_.size(), -1);
    piece_of_patch_.assign(patch_index_.size(), 0);
    patches_of_piece_.clear();
    std::vector<bool> seen(patch_index_.size(), false);
    for (std::int32_t patch : patch_of_face_) {
      const std::uint32_t index = patch_index_.at(patch), root = sets.find(index);
      if (piece_of_root[root] < 0) {
        piece_of_root[root] = static_cast<std::int64_t>(patches_of_piece_.size());
        patches_of_piece_.emplace_back();
      }
      piece_of_patch_[index] = static_cast<std::uint32_t>(piece_of_root[root]);
      if (!seen[index]) {
        seen[index] = true;
        patches_of_piece_[piece_of_patch_[index]].push_back(patch);
      }
    }
    for (auto& patches : patches_of_piece_) std::sort(patches.begin(), patches.end());
  }

  // A polyline is a cut when it was kept or its removal was undone; one the simulated copy merged
  // to a point (neither removed nor kept by the Unfolder) is a cut exactly when it separates two
  // pieces.
  bool is_cut(std::uint32_t k) const {
    if (removed_[k]) return false;
    const auto& patches = graph_.polylines[k].patches;
    return optimised_kept_[k] || restored_[k] ||
           piece_of_patch(patches[0]) != piece_of_patch(patches[1]);
  }

  // A piece and its inner cuts, as the cache knows it.
  using PieceKey = std::pair<std::vector<std::int32_t>, std::vector<std::uint32_t>>;

  PieceKey key_of(std::uint32_t piece) const {
    PieceKey key{patches_of_piece_[piece], {}};
    for (std::uint32_t k = 0; k < graph_.polylines.size(); ++k) {
      const auto& patches = graph_.polylines[k].patches;
      if (is_cut(k) && piece_of_patch(patches[0]) == piece && piece_of_patch(patches[1]) == piece)
        key.second.push_back(k);
    }
    return key;
  }

  Verdict simulate(const PieceKey& key) const {
    std::vector<std::uint32_t> faces;
    const std::vector<std::int32_t>& patches = key.first;
    for (std::uint32_t f = 0; f < embedded_.remesh.labels.size(); ++f)
      if (std::binary_search(patches.begin(), patches.end(), embedded_.remesh.labels[f]))
        faces.push_back(f);
    std::vector<MeshEdge> cuts;
    for (std::size_t j = 0; j < embedded_.graph.polylines.size(); ++j)
      if (std::binary_search(key.second.begin(), key.second.end(), embedded_.full_polyline[j]))
        cuts.insert(cuts.end(), embedded_.graph.polylines[j].edges.begin(),
                    embedded_.graph.polylines[j].edges.end());
    if (faces.size() == embedded_.remesh.labels.size() && cuts.empty())
      return Verdict{};  // a closed shell stays on
    const auto within = [&](const PieceEvaluation& e) {
      return e.status == ExtractionStatus::kExtracted && e.max_stretch <= o_.max_stretch;
    };
    const auto verdict = [](const PieceEvaluation& e, bool gentle) {
      return Verdict{e.status == ExtractionStatus::kInfeasible ? kStuck : e.max_stretch, gentle};
    };
    const bool recorded_gentle = records_.at(key.first).gentle && gentle_;
    const PieceEvaluation first =
        (recorded_gentle ? gentle_ : standard_)(faces, cuts, o_.max_stretch);
    if (within(first) || recorded_gentle || !gentle_ || !o_.retry.gentle_pull)
      return verdict(first, recorded_gentle);
    const PieceEvaluation second = gentle_(faces, cuts, o_.max_stretch);
    return within(second) ? verdict(second, true) : verdict(first, false);
  }

  void verify_new_pieces(VerificationResult& out) {
    std::vector<PieceKey> pending;
    for (std::uint32_t p = 0; p < patches_of_piece_.size(); ++p)
      if (PieceKey key = key_of(p); !verdicts_.count(key)) pending.push_back(std::move(key));
    std::vector<Verdict> verdicts(pending.size());
    tbb::parallel_for(std::size_t{0}, pending.size(),
                      [&](std::size_t i) { verdicts[i] = simulate(pending[i]); });
    for (std::size_t i = 0; i < pending.size(); ++i) verdicts_.emplace(pending[i], verdicts[i]);
    out.evaluations += pending.size();
  }

  // Undoes the most recent removal inside every failing piece; false when none is left to undo.
  bool undo_on_failing_pieces(VerificationResult& out) {
    std::vector<std::size_t> to_undo;
    for (std::uint32_t p = 0; p < patches_of_piece_.size(); ++p) {
      if (verdicts_.at(key_of(p)).stretch <= o_.max_stretch) continue;
      for (std::size_t i = optimised_.removals.size(); i-- > 0;) {
        const auto& patches = graph_.polylines[optimised_.removals[i].polyline].patches;
        if (!undone_[i] && piece_of_patch(patches[0]) == p && piece_of_patch(patches[1]) == p) {
          to_undo.push_back(i);
          break;
        }
      }
    }
    if (to_undo.empty()) return false;
    for (std::size_t i : to_undo) undone_[i] = true;
    compute_pieces();
    for (std::size_t i : to_undo) {
      const UnfoldRemoval& r = optimised_.removals[i];
      const auto& patches = graph_.polylines[r.polyline].patches;
      for (int side = 0; side < 2; ++side)
        records_[patches_of_piece_[piece_of_patch(patches[side])]] = {r.stretch_before[side],
                                                                      r.gentle_before[side]};
      out.notes.push_back("restored the cut between patches " + std::to_string(patches[0]) +
                          " and " + std::to_string(patches[1]) + " (" +
                          format_number(graph_.polylines[r.polyline].length_mm) +
                          " mm): its piece did not verify");
    }
    out.restored_cuts += to_undo.size();
    return true;
  }

  void finish(VerificationResult& out) {
    UnfoldResult& r = out.layout = optimised_;
    const bool renumbered = out.restored_cuts > 0;
    r.pieces = patches_of_piece_.size();
    r.piece_gentle.assign(r.pieces, false);
    r.piece_max_stretch.assign(r.pieces, 1.0);
    out.piece_stretch.assign(r.pieces, 1.0);
    std::vector<std::uint32_t> optimised_id(r.pieces);
    for (std::size_t f = 0; f < patch_of_face_.size(); ++f) {
      const std::uint32_t piece = piece_of_patch(patch_of_face_[f]);
      if (!renumbered)
        optimised_id[piece] = static_cast<std::uint32_t>(optimised_.piece_of_face[f]);
    }
    for (std::uint32_t p = 0; p < r.pieces; ++p) {
      const std::uint32_t id = renumbered ? p : optimised_id[p];
      const Verdict& v = verdicts_.at(key_of(p));
      r.piece_gentle[id] = v.gentle;
      r.piece_max_stretch[id] = records_.at(patches_of_piece_[p]).optimised_stretch;
      out.piece_stretch[id] = v.stretch;
    }
    if (renumbered)
      for (std::size_t f = 0; f < patch_of_face_.size(); ++f)
        r.piece_of_face[f] = static_cast<std::int32_t>(piece_of_patch(patch_of_face_[f]));
    r.kept_polylines.clear();
    r.total_cut_length_mm = 0;
    for (std::uint32_t k = 0; k < graph_.polylines.size(); ++k)
      if (is_cut(k)) {
        r.kept_polylines.push_back(k);
        r.total_cut_length_mm += graph_.polylines[k].length_mm;
      }
    std::vector<UnfoldRemoval> removals;
    for (std::size_t i = 0; i < optimised_.removals.size(); ++i)
      if (!undone_[i]) removals.push_back(optimised_.removals[i]);
    r.removals = std::move(removals);
    r.max_stretch = *std::max_element(r.piece_max_stretch.begin(), r.piece_max_stretch.end());
    out.max_stretch = *std::max_element(out.piece_stretch.begin(), out.piece_stretch.end());
    out.verified = true;
  }

  const std::vector<std::int32_t>& patch_of_face_;
  const CutGraph& graph_;
  const UnfoldResult& optimised_;
  const EmbeddedLayout& embedded_;
  const PieceEvaluator& standard_;
  const PieceEvaluator& gentle_;
  const VerificationOptions& o_;
  std::vector<bool> undone_, removed_, restored_, optimised_kept_;
  std::map<std::int32_t, std::uint32_t> patch_index_;
  std::vector<std::uint32_t> piece_of_patch_;
  std::vector<std::vector<std::int32_t>> patches_of_piece_;
  std::map<std::vector<std::int32_t>, PieceRecord> records_;
  std::map<PieceKey, Verdict> verdicts_;
};

}  // namespace

VerificationResult verify_on_remesh(const IndexedMesh& mesh_mm,
                                    const std::vector<std::int32_t>& patch_of_face,
                                    const CutGraph& graph, const UnfoldResult& optimised,
                                    const ExtractionOptions& extraction,
                                    const VerificationOptions& options) {
  if (!(options.edge_mm > 0)) throw UsageError("verification: edge_mm must be positive");
  ExtractionCastOptions cast_options;
  cast_options.grid_cells_longest = options.cast_grid_cells;
  const ExtractionCast cast(mesh_mm, cast_options);
  std::string why_not;
  std::optional<EmbeddedLayout> embedded;
  try {
    embedded = embed_layout(mesh_mm, patch_of_face, graph, cast, options.edge_mm,
                            options.cut_curves, why_not);
  } catch (const InvalidMesh& e) {
    why_not = e.what();
  }
  if (!embedded) {
    VerificationResult out;
    out.layout = optimised;
    out.notes.push_back("could not verify on a " + format_number(options.edge_mm) +
                        " mm remesh: " + why_not);
    return out;
  }
  ExtractionOptions o = extraction;
  o.target_edge_mm = 0;  // the remesh is the simulation mesh
  const PieceEvaluator standard = simulation_evaluator(cast, embedded->remesh.mesh, o);
  const PieceEvaluator gentle =
      options.retry.gentle_pull
          ? simulation_evaluator(cast, embedded->remesh.mesh, gentle_pull(o, options.retry))
          : PieceEvaluator{};
  VerificationResult out =
      Verifier(patch_of_face, graph, optimised, *embedded, standard, gentle, options).run();
  out.remesh_faces = embedded->remesh.mesh.triangles.size();
  return out;
}

}  // namespace flexcast
