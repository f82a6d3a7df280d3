#include "planner/unfolder/unfolder.h"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <set>

#include "planner/errors.h"
#include "planner/extraction/mold_piece.h"
#include "planner/mesh/disjoint_sets.h"
#include "planner/text_format.h"

namespace flexcast {

PieceEvaluator simulation_evaluator(const ExtractionCast& cast, const IndexedMesh& surface_mm,
                                    const ExtractionOptions& options) {
  return [&cast, &surface_mm, options](const std::vector<std::uint32_t>& faces,
                                       const std::vector<MeshEdge>& cuts, double abort_stretch) {
    const MoldPiece piece = make_mold_piece(surface_mm, faces, cuts);
    ExtractionOptions o = options;
    o.abort_stretch = abort_stretch;
    const ExtractionResult r = simulate_extraction(cast, piece.mesh, o);
    return PieceEvaluation{r.status, r.max_principal_stretch, r.face_max_stretch, r.start,
                           r.start_point_mm};
  };
}

namespace {

constexpr double kInfeasible = std::numeric_limits<double>::infinity();

enum class EntryState { kUnevaluated, kFresh, kStale, kAborted };

struct Entry {
  double score = 0;  // max stretch; +inf when the piece does not come off
  EntryState state = EntryState::kUnevaluated;
  std::vector<double> face_max_stretch;  // of a fresh evaluation, in candidate face order
  bool gentle = false;                   // a fresh evaluation came off under the gentle pull
  int start = 0;                         // ... from this start (0: the seed's pull)
  Eigen::Vector3d start_point_mm{0, 0, 0};
};

/// A candidate piece: the faces of one or two pieces merged, and the cuts left inside them.
struct Candidate {
  std::vector<std::uint32_t> faces;
  std::vector<MeshEdge> cuts;
  bool closed = false;      // covers the whole surface with no cut: cannot come off
  bool second_try = false;  // a merge or an initial patch: worth a gentle pull if it fails
};

/// A candidate's evaluation and the pull that gave it.
struct Evaluated {
  PieceEvaluation evaluation;
  bool gentle_tried = false;  // the standard pull failed in full and the gentle one ran
  bool gentle = false;        // the gentle pull came off within the limit; `evaluation` is its own
};

class Unfolder {
 public:
  Unfolder(const IndexedMesh& mesh, const std::vector<std::int32_t>& patch_of_face,
           const CutGraph& graph, const PieceEvaluator& evaluate, const UnfoldOptions& options)
      : mesh_(mesh), graph_(graph), evaluate_(evaluate), o_(options) {
    std::map<std::int32_t, std::uint32_t> compact;
    for (std::int32_t p : patch_of_face) compact.emplace(p, 0);
    std::uint32_t next = 0;
    for (auto& [id, index] : compact) index = next++;
    patch_of_face_.resize(patch_of_face.size());
    faces_of_patch_.resize(compact.size());
    for (std::uint32_t f = 0; f < patch_of_face.size(); ++f) {
      patch_of_face_[f] = compact[patch_of_face[f]];
      faces_of_patch_[patch_of_face_[f]].push_back(f);
    }
    for (const CutPolyline& line : graph.polylines)
      polyline_patches_.push_back({compact.at(line.patches[0]), compact.at(line.patches[1])});
    sets_ = DisjointSets(compact.size());
    members_.resize(compact.size());
    for (std::uint32_t p = 0; p < compact.size(); ++p) members_[p] = {p};
    piece_stretch_.assign(compact.size(), 1.0);
    piece_gentle_.assign(compact.size(), false);
    piece_start_.assign(compact.size(), 0);
    piece_start_point_.assign(compact.size(), Eigen::Vector3d::Zero());
    face_stretch_.assign(mesh.triangles.size(), 1.0);
    active_.assign(graph.polylines.size(), true);
    entries_.resize(graph.polylines.size());
  }

  UnfoldResult run() {
    if (o_.max_stretch <= 1.0)
      throw InvalidOption("max_stretch",
                          "must exceed 1 (no stretch), got " + std::to_string(o_.max_stretch));
    if (o_.batch_size == 0) throw InvalidOption("batch_size", "must be positive");
    tbb::task_arena arena(o_.threads > 0 ? o_.threads : tbb::task_arena::automatic);
    arena.execute([&] {
      evaluate_initial_patches();
      result_.history.push_back(snapshot());
      evaluate_all_removals();
      greedy_loop();
    });
    finish();
    return std::move(result_);
  }

 private:
  std::uint32_t find(std::uint32_t p) { return sets_.find(p); }

  bool within_limit(const PieceEvaluation& e) const {
    return e.status == ExtractionStatus::kExtracted && e.max_stretch <= o_.max_stretch;
  }

  std::vector<Evaluated> evaluate_many(const std::vector<Candidate>& candidates,
                                       const std::vector<double>& abort_at) {
    std::vector<Evaluated> out(candidates.size());
    tbb::parallel_for(std::size_t{0}, candidates.size(), [&](std::size_t i) {
      const Candidate& c = candidates[i];
      if (c.closed) {
        out[i].evaluation.status = ExtractionStatus::kInfeasible;
        out[i].evaluation.max_stretch = kInfeasible;
        return;
      }
      out[i].evaluation = evaluate_(c.faces, c.cuts, abort_at[i]);
      // A final failure earns the second try (run in full); an early abort is not final, it is
      // redone in full when it surfaces.
      const PieceEvaluation& e = out[i].evaluation;
      const bool aborted_early =
          e.status == ExtractionStatus::kAborted && abort_at[i] < o_.max_stretch;
      if (c.second_try && o_.gentle_evaluate && !aborted_early && !within_limit(e)) {
        out[i].gentle_tried = true;
        PieceEvaluation gentle = o_.gentle_evaluate(c.faces, c.cuts, o_.max_stretch);
        if (within_limit(gentle)) {
          out[i].evaluation = std::move(gentle);
          out[i].gentle = true;
        }
      }
    });
    for (std::size_t i = 0; i < candidates.size(); ++i) {
      if (candidates[i].closed) continue;
      ++result_.evaluations;
      if (out[i].evaluation.status == ExtractionStatus::kAborted && !out[i].gentle)
        ++result_.aborted_evaluations;
      if (out[i].gentle_tried) {
        ++result_.evaluations;
        ++result_.gentle_evaluations;
      }
      if (out[i].gentle) ++result_.gentle_rescues;
      if (!out[i].gentle && out[i].evaluation.start > 0 && within_limit(out[i].evaluation))
        ++result_.peel_rescues;
    }
    return out;
  }

  void evaluate_initial_patches() {
    std::vector<Candidate> patches(faces_of_patch_.size());
    for (std::uint32_t p = 0; p < patches.size(); ++p) {
      patches[p].faces = faces_of_patch_[p];
      patches[p].second_try = true;
    }
    const std::vector<Evaluated> evals =
        evaluate_many(patches, std::vector<double>(patches.size(), o_.max_stretch));
    std::vector<double> scores;
    for (std::uint32_t p = 0; p < evals.size(); ++p) {
      const PieceEvaluation& e = evals[p].evaluation;
      piece_gentle_[p] = evals[p].gentle;
      piece_start_[p] = e.start;
      piece_start_point_[p] = e.start_point_mm;
      const bool ok = within_limit(e);
      piece_stretch_[p] = e.status == ExtractionStatus::kInfeasible ? kInfeasible : e.max_stretch;
      for (std::size_t i = 0; i < patches[p].faces.size() && i < e.face_max_stretch.size(); ++i)
        face_stretch_[patches[p].faces[i]] = e.face_max_stretch[i];
      result_.initial_max_stretch = std::max(result_.initial_max_stretch, piece_stretch_[p]);
      if (!ok && result_.initial_feasible) {
        result_.initial_feasible = false;
        result_.warnings.push_back(
            "initial patch " + std::to_string(p) + " (" + std::to_string(patches[p].faces.size()) +
            " faces) does not extract within the stretch limit (" +
            extraction_status_name(e.status) + ", stretch " + format_number(e.max_stretch) +
            "); use more patches or a higher max_stretch");
      }
      if (std::isfinite(e.max_stretch)) scores.push_back(e.max_stretch);
    }
    threshold_ = std::min(o_.max_stretch, std::max(1.0, percentile(scores)));
  }

  Candidate candidate_for(std::uint32_t c) {
    const std::uint32_t a = find(polyline_patches_[c][0]), b = find(polyline_patches_[c][1]);
    Candidate cand;
    std::vector<std::uint32_t> patches = members_[a];
    if (b != a) patches.insert(patches.end(), members_[b].begin(), members_[b].end());
    for (std::uint32_t p : patches)
      cand.faces.insert(cand.faces.end(), faces_of_patch_[p].begin(), faces_of_patch_[p].end());
    std::sort(cand.faces.begin(), cand.faces.end());
    for (std::uint32_t d = 0; d < graph_.polylines.size(); ++d) {
      if (d == c || !active_[d]) continue;
      const std::uint32_t da = find(polyline_patches_[d][0]), db = find(polyline_patches_[d][1]);
      if ((da == a || da == b) && (db == a || db == b))
        cand.cuts.insert(cand.cuts.end(), graph_.polylines[d].edges.begin(),
                         graph_.polylines[d].edges.end());
    }
    cand.closed = cand.faces.size() == mesh_.triangles.size() && cand.cuts.empty();
    cand.second_try = b != a;
    return cand;
  }

  void evaluate_entries(const std::vector<std::uint32_t>& ids) {
    std::vector<Candidate> candidates;
    std::vector<double> abort_at;
    for (std::uint32_t c : ids) {
      candidates.push_back(candidate_for(c));
      // A popped aborted entry is evaluated in full (up to the limit), everything else aborts
      // early.
      abort_at.push_back(entries_[c].state == EntryState::kAborted ? o_.max_stretch : threshold_);
      if (entries_[c].state == EntryState::kStale) ++result_.stale_evaluations;
    }
    const std::vector<Evaluated> evals = evaluate_many(candidates, abort_at);
    for (std::size_t i = 0; i < ids.size(); ++i) {
      Entry& entry = entries_[ids[i]];
      if (entry.state != EntryState::kUnevaluated) heap_.erase({entry.score, ids[i]});
      const PieceEvaluation& e = evals[i].evaluation;
      entry.gentle = evals[i].gentle;
      entry.start = e.start;
      entry.start_point_mm = e.start_point_mm;
      entry.score = e.status == ExtractionStatus::kInfeasible ? kInfeasible : e.max_stretch;
      // Aborted at the limit itself is final: the removal is infeasible.
      const bool aborted_early =
          e.status == ExtractionStatus::kAborted && abort_at[i] < o_.max_stretch;
      entry.state = aborted_early ? EntryState::kAborted : EntryState::kFresh;
      entry.face_max_stretch =
          entry.state == EntryState::kFresh ? e.face_max_stretch : std::vector<double>{};
      heap_.insert({entry.score, ids[i]});
    }
    raise_threshold();
  }

  void evaluate_all_removals() {
    std::vector<std::uint32_t> batch;
    for (std::uint32_t c = 0; c < graph_.polylines.size(); ++c) {
      batch.push_back(c);
      if (batch.size() == o_.batch_size || c + 1 == graph_.polylines.size()) {
        evaluate_entries(batch);
        batch.clear();
      }
    }
  }

  void greedy_loop() {
    while (!heap_.empty()) {
      const auto [score, top] = *heap_.begin();
      if (entries_[top].state == EntryState::kFresh) {
        if (!(score <= o_.max_stretch)) break;  // the best removal left is infeasible
        apply(top);
        continue;
      }
      std::vector<std::uint32_t> batch;
      for (auto it = heap_.begin(); it != heap_.end() && batch.size() < o_.batch_size; ++it) {
        if (entries_[it->second].state == EntryState::kFresh) break;
        batch.push_back(it->second);
      }
      evaluate_entries(batch);
    }
    if (result_.history.size() == 1)
      result_.warnings.push_back("no cut could be removed within max_stretch " +
                                 format_number(o_.max_stretch) +
                                 "; the result is the initial layout");
  }

  void apply(std::uint32_t c) {
    // Fresh means evaluated against the current layout: its record is the merged piece's.
    const Candidate cand = candidate_for(c);
    const Entry& entry = entries_[c];
    const std::uint32_t a = find(polyline_patches_[c][0]), b = find(polyline_patches_[c][1]);
    const std::uint32_t root = std::min(a, b);
    result_.removals.push_back(
        {c, a != b, {piece_stretch_[a], piece_stretch_[b]}, {piece_gentle_[a], piece_gentle_[b]}});
    if (a != b) {
      const std::uint32_t other = std::max(a, b);
      sets_.unite(a, b);  // the smaller root, `root`, stays
      members_[root].insert(members_[root].end(), members_[other].begin(), members_[other].end());
      members_[other].clear();
    }
    active_[c] = false;
    heap_.erase({entries_[c].score, c});
    piece_stretch_[root] = entry.score;
    piece_gentle_[root] = entry.gentle;
    piece_start_[root] = entry.start;
    piece_start_point_[root] = entry.start_point_mm;
    for (std::size_t i = 0; i < cand.faces.size() && i < entry.face_max_stretch.size(); ++i)
      face_stretch_[cand.faces[i]] = entry.face_max_stretch[i];
    // Mailboxing: removals on the border of the merged piece are now out of date.
    for (std::uint32_t d = 0; d < graph_.polylines.size(); ++d) {
      if (!active_[d] || entries_[d].state == EntryState::kUnevaluated) continue;
      if (find(polyline_patches_[d][0]) == root || find(polyline_patches_[d][1]) == root)
        if (entries_[d].state == EntryState::kFresh) {
          entries_[d].state = EntryState::kStale;
          entries_[d].face_max_stretch.clear();
        }
    }
    result_.history.push_back(snapshot());
    if (o_.on_progress) {
      const UnfoldStep& s = result_.history.back();
      o_.on_progress({s.step, s.pieces, s.total_cut_length_mm,
                      result_.history.front().total_cut_length_mm, threshold_,
                      result_.evaluations});
    }
  }

  void raise_threshold() {
    std::vector<double> scores;
    for (const auto& [score, id] : heap_)
      if (std::isfinite(score)) scores.push_back(score);
    if (!scores.empty())
      threshold_ = std::min(o_.max_stretch, std::max(threshold_, percentile(scores)));
  }

  double percentile(std::vector<double> values) const {
    if (values.empty()) return 1.0;
    const auto k =
        static_cast<std::size_t>(o_.abort_percentile * static_cast<double>(values.size() - 1));
    std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
    return values[k];
  }

  UnfoldStep snapshot() {
    UnfoldStep s;
    s.step = result_.history.size();
    for (std::uint32_t d = 0; d < active_.size(); ++d)
      if (active_[d]) s.total_cut_length_mm += graph_.polylines[d].length_mm;
    for (std::uint32_t p = 0; p < members_.size(); ++p)
      if (find(p) == p) {
        ++s.pieces;
        s.max_stretch = std::max(s.max_stretch, piece_stretch_[p]);
      }
    s.evaluations = result_.evaluations;
    return s;
  }

  void finish() {
    std::vector<std::int32_t> piece_of_root(members_.size(), -1);
    result_.piece_of_face.resize(patch_of_face_.size());
    std::int32_t pieces = 0;
    for (std::uint32_t f = 0; f < patch_of_face_.size(); ++f) {
      const std::uint32_t r = find(patch_of_face_[f]);
      if (piece_of_root[r] < 0) piece_of_root[r] = pieces++;
      result_.piece_of_face[f] = piece_of_root[r];
    }
    result_.face_start.resize(patch_of_face_.size());
    for (std::uint32_t f = 0; f < patch_of_face_.size(); ++f)
      result_.face_start[f] = piece_start_[find(patch_of_face_[f])];
    result_.pieces = static_cast<std::size_t>(pieces);
    result_.piece_gentle.assign(result_.pieces, false);
    result_.piece_max_stretch.assign(result_.pieces, 1.0);
    result_.piece_start.assign(result_.pieces, 0);
    result_.piece_start_point_mm.assign(result_.pieces, Eigen::Vector3d::Zero());
    for (std::uint32_t p = 0; p < members_.size(); ++p)
      if (find(p) == p) {
        const auto id = static_cast<std::size_t>(piece_of_root[p]);
        result_.piece_start[id] = piece_start_[p];
        result_.piece_start_point_mm[id] = piece_start_point_[p];
        result_.piece_gentle[id] = piece_gentle_[p];
        result_.piece_max_stretch[id] = piece_stretch_[p];
      }
    for (std::uint32_t d = 0; d < active_.size(); ++d)
      if (active_[d]) result_.kept_polylines.push_back(d);
    const UnfoldStep last = snapshot();
    result_.max_stretch = last.max_stretch;
    result_.total_cut_length_mm = last.total_cut_length_mm;
    result_.initial_cut_length_mm = graph_.total_length_mm;
    result_.face_max_stretch = face_stretch_;
  }

  const IndexedMesh& mesh_;
  const CutGraph& graph_;
  const PieceEvaluator& evaluate_;
  const UnfoldOptions& o_;
  std::vector<std::uint32_t> patch_of_face_;
  std::vector<std::vector<std::uint32_t>> faces_of_patch_;
  std::vector<std::array<std::uint32_t, 2>> polyline_patches_;
  DisjointSets sets_{0};
  std::vector<std::vector<std::uint32_t>> members_;
  std::vector<double> piece_stretch_, face_stretch_;
  std::vector<bool> active_, piece_gentle_;
  std::vector<int> piece_start_;                    // start that freed every piece (0: the seed's)
  std::vector<Eigen::Vector3d> piece_start_point_;  // where its peel started, mm
  std::vector<Entry> entries_;
  std::set<std::pair<double, std::uint32_t>> heap_;
  double threshold_ = 1.0;
  UnfoldResult result_;
};

}  // namespace

UnfoldResult run_unfolder(const IndexedMesh& mesh_mm,
                          const std::vector<std::int32_t>& patch_of_face, const CutGraph& graph,
                          const PieceEvaluator& evaluate, const UnfoldOptions& options) {
  return Unfolder(mesh_mm, patch_of_face, graph, evaluate, options).run();
}

}  // namespace flexcast
