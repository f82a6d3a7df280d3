// What the extraction search does on one patch layout (issue 25): every initial patch and every
// merge of two neighbouring patches, simulated as the Unfolder does (on the copy decimated to
// 4 mm edges, the stage's pull), first with the seed's pull only (as before issue 25) and then
// with the search and the stop at rest. One
// line per piece: how the seed's pull ended (extracted / aborted / stuck), its stretch and steps,
// and, for a stuck one, the start the search kept, its stretch, the starts tried and the CPU
// time of both. The closing lines count the pieces the search freed and the time it cost.
// With --stage, the whole unfold stage (optimisation and verification) instead, once with the
// seed's pull only (as before issue 25) and once with the search and the stop at rest: pieces,
// stretch, peel rescues and CPU time.
//   start_probe patches.ply [--starts K] [--merges N] [--stage]
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <set>

#include "planner/extraction/extraction_cast.h"
#include "planner/extraction/mold_piece.h"
#include "planner/patchgen/patch_ply.h"
#include "planner/unfolder/cut_graph.h"
#include "planner/unfolder/retry_policy.h"
#include "planner/unfolder/simulation_proxy.h"
#include "planner/unfolder/unfold_command.h"

namespace {

using namespace flexcast;

double cpu_seconds() {
  return static_cast<double>(std::clock()) / CLOCKS_PER_SEC;
}

struct Tally {
  int pieces = 0, stuck = 0, freed = 0, freed_within = 0;
  double seed_s = 0, search_s = 0;
};

// The faces of patches `a` and `b` and the cuts left between them (every other polyline joining
// the two), as the Unfolder builds a merge.
void merge_of(const SimulationProxy& proxy, std::int32_t a, std::int32_t b, std::uint32_t removed,
              std::vector<std::uint32_t>& faces, std::vector<MeshEdge>& cuts) {
  for (std::uint32_t f = 0; f < proxy.patch_of_face.size(); ++f)
    if (proxy.patch_of_face[f] == a || proxy.patch_of_face[f] == b) faces.push_back(f);
  for (std::uint32_t d = 0; d < proxy.graph.polylines.size(); ++d) {
    const auto& p = proxy.graph.polylines[d].patches;
    if (d != removed && a != b && ((p[0] == a && p[1] == b) || (p[0] == b && p[1] == a)))
      cuts.insert(cuts.end(), proxy.graph.polylines[d].edges.begin(),
                  proxy.graph.polylines[d].edges.end());
  }
}

void probe(const ExtractionCast& cast, const IndexedMesh& mesh, const std::string& name,
           const std::vector<std::uint32_t>& faces, const std::vector<MeshEdge>& cuts,
           const ExtractionOptions& seed, const ExtractionOptions& search, double limit,
           Tally& tally) {
  const MoldPiece piece = make_mold_piece(mesh, faces, cuts);
  double t0 = cpu_seconds();
  const ExtractionResult a = simulate_extraction(cast, piece.mesh, seed);
  const double seed_s = cpu_seconds() - t0;
  ++tally.pieces;
  tally.seed_s += seed_s;
  std::printf("%-16s %5zu faces  seed %-10s %6.3f %4d steps", name.c_str(), faces.size(),
              extraction_status_name(a.status), a.max_principal_stretch, a.steps);
  if (a.status != ExtractionStatus::kInfeasible) {
    tally.search_s += seed_s;
    std::printf("\n");
    return;
  }
  ++tally.stuck;
  t0 = cpu_seconds();
  const ExtractionResult b = simulate_extraction(cast, piece.mesh, search);
  const double search_s = cpu_seconds() - t0;
  tally.search_s += search_s;
  if (b.extracted()) ++tally.freed;
  if (b.extracted() && b.max_principal_stretch <= limit) ++tally.freed_within;
  std::printf("  search: %s %s %.3f, %d starts, %.2f s (seed %.2f s)\n",
              extraction_start_name(b.start).c_str(), extraction_status_name(b.status),
              b.max_principal_stretch, b.starts_tried, search_s, seed_s);
}

// The unfold stage on `path` with `extraction`: one line of its result and CPU time.
void stage_line(const std::string& path, const char* name, const ExtractionOptions& extraction) {
  UnfoldStageOptions o;
  o.patches = path;
  o.output = std::filesystem::temp_directory_path() / "start_probe_cut_layout.json";
  o.extraction = extraction;
  const double t0 = cpu_seconds();
  const UnfoldStageResult r = run_unfold_stage(o);
  const double cpu_s = cpu_seconds() - t0;
  std::printf(
      "%-12s %2zu pieces, stretch %.3f (verified %.3f, %zu cuts restored), %zu evaluations,"
      " %zu peel rescues, %.1f s CPU\n",
      name, r.layout.pieces, r.layout.max_stretch, r.layout.verified_max_stretch,
      r.layout.restored_cuts, r.run.result.evaluations, r.run.result.peel_rescues, cpu_s);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"start_probe: the extraction search on every patch and merge of a layout"};
  std::string path;
  int starts = 3;  // the stage's default is 0 (retry_policy.h): the probe measures the search
  int merges = 1000;
  app.add_option("patches", path, "patches.ply (PatchGen's layout, mm)")->required();
  app.add_option("--starts", starts, "extremities a stuck pull is searched from");
  app.add_option("--merges", merges, "at most this many merges of two neighbours");
  bool stage = false;
  app.add_flag("--stage", stage, "the whole unfold stage with and without the search");
  CLI11_PARSE(app, argc, argv);
  if (stage) {
    ExtractionOptions seed = unfold_extraction_options();
    seed.extremity_starts = 0;
    seed.stop_at_rest = false;
    stage_line(path, "seed's pull", seed);
    ExtractionOptions search = unfold_extraction_options();
    search.extremity_starts = starts;
    stage_line(path, "search", search);
    return 0;
  }
  const PatchPly patches = read_patch_ply(path);
  const CutGraph graph = build_cut_graph(patches.mesh, patches.patch_of_face);
  std::string why_not;
  const auto proxy = make_simulation_proxy(patches.mesh, patches.patch_of_face, graph, 0, why_not,
                                           RetryPolicy{}.sim_edge_mm);
  if (!proxy) {
    std::fprintf(stderr, "start_probe: no 4 mm copy: %s\n", why_not.c_str());
    return 1;
  }
  const ExtractionCast cast(patches.mesh);
  ExtractionOptions seed = unfold_extraction_options();
  seed.extremity_starts = 0;
  seed.abort_stretch = 1.5;
  ExtractionOptions search = seed;
  search.extremity_starts = starts;
  search.stop_at_rest = true;
  Tally tally;
  std::set<std::int32_t> ids(proxy->patch_of_face.begin(), proxy->patch_of_face.end());
  for (std::int32_t p : ids) {
    std::vector<std::uint32_t> faces;
    std::vector<MeshEdge> cuts;
    merge_of(*proxy, p, p, UINT32_MAX, faces, cuts);
    probe(cast, proxy->mesh, "patch " + std::to_string(p), faces, cuts, seed, search, 1.5, tally);
  }
  std::set<std::pair<std::int32_t, std::int32_t>> done;
  for (std::uint32_t c = 0; c < proxy->graph.polylines.size() && merges > 0; ++c) {
    const auto& p = proxy->graph.polylines[c].patches;
    if (!done.insert(std::minmax(p[0], p[1])).second) continue;
    std::vector<std::uint32_t> faces;
    std::vector<MeshEdge> cuts;
    merge_of(*proxy, p[0], p[1], c, faces, cuts);
    probe(cast, proxy->mesh, "merge " + std::to_string(p[0]) + "+" + std::to_string(p[1]), faces,
          cuts, seed, search, 1.5, tally);
    --merges;
  }
  std::printf("%d pieces, %d stuck under the seed's pull, %d freed by the search (%d within 1.5)\n",
              tally.pieces, tally.stuck, tally.freed, tally.freed_within);
  std::printf("CPU: seed's pull %.1f s, with the search %.1f s (%.2fx)\n", tally.seed_s,
              tally.search_s, tally.search_s / std::max(1e-9, tally.seed_s));
  return 0;
}
