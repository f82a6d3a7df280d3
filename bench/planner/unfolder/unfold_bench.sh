#!/usr/bin/env bash
# Unfolder results (issue 6) for meshes scaled to 120 mm: initial patches, final pieces, cut length
# as a fraction of the initial patch-boundary length, max stretch, evaluations (stale, aborted),
# wall time and peak memory, the kept copy's merged junction pairs, the evaluations on every copy
# tried, and the gentle second pull's tries and rescues. Default: every mesh
# in ../shared/meshes (skipped if absent).
# FIGURINE=1 adds the seed's figurine size: the elephant Loop-subdivided to 193K triangles
# (patchgen's time is printed apart). UNFOLD_ARGS adds options to every unfold run, e.g.
# "--sim-edge-mm 0" to simulate every mesh at its own resolution. A third line per mesh gives the
# gate and the verification on a 2 mm remesh (issue 17): feasible, verified and optimised stretch,
# cuts restored, cut tortuosity; a layout that is not removable (exit 3) is still measured.
#   bench/planner/unfolder/unfold_bench.sh [BUILD_DIR] [MESH ...]
set -uo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/../../.." && pwd)"
build="${1:-$here/build}"
shift || true
meshes=("$@")
if ((${#meshes[@]} == 0)); then
  shopt -s nullglob
  meshes=("$here"/../shared/meshes/*.{obj,off})
fi
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
if [[ "${FIGURINE:-0}" == 1 && -f "$here/../shared/meshes/elephant.obj" ]]; then
  "$build/bench/planner/check/make_dense_mesh" "$here/../shared/meshes/elephant.obj" "$work/elephant-193k.obj" 190000 > /dev/null
  meshes+=("$work/elephant-193k.obj")
fi
((${#meshes[@]})) || { echo "no meshes (../shared/meshes absent): nothing to measure"; exit 0; }
printf "%-22s %8s %7s %6s %9s %8s %6s %6s %7s %8s %8s\n" mesh faces patches pieces cut_frac stretch evals stale aborted wall_s peak_MB
for mesh in "${meshes[@]}"; do
  name="$(basename "$mesh")"
  patchgen_start=$EPOCHREALTIME
  "$build/planner/flexmold" patchgen "$mesh" --units auto --size-mm 120 -o "$work/p.ply" > /dev/null 2>&1 || {
    echo "$name: patchgen failed"; continue; }
  patchgen_s=$(python3 -c "print($EPOCHREALTIME - $patchgen_start)")
  rc=0
  /usr/bin/time -f "%e %M" -o "$work/time" timeout "${UNFOLD_TIMEOUT_S:-1200}" \
    "$build/planner/flexmold" unfold "$work/p.ply" -o "$work/c.json" --json ${UNFOLD_ARGS:-} \
    > "$work/u.json" 2> /dev/null || rc=$?
  # Exit 3 (not removable) still writes the layout and its numbers (issue 17).
  if ((rc != 0 && rc != 3)); then echo "$name: unfold failed or timed out (exit $rc)"; continue; fi
  read -r wall rss < "$work/time"
  python3 - "$work/u.json" "$name" "$wall" "$rss" "$(grep -c '^3 ' "$work/p.ply")" <<'PY'
import json, sys
u = json.load(open(sys.argv[1]))
print("%-22s %8s %7d %6d %9.3f %8.3f %6d %6d %7d %8.1f %8.0f" % (
    sys.argv[2], sys.argv[5], u["initial_patches"], u["pieces"], u["cut_length_fraction"], u["max_stretch"],
    u["evaluations"], u["stale_evaluations"], u["aborted_evaluations"], float(sys.argv[3]), int(sys.argv[4]) / 1024))
PY
  printf "%-22s patchgen %.1f s; simulated %s\n" "" "$patchgen_s" \
    "$(python3 -c 'import json,sys; u = json.load(open(sys.argv[1])); print("%s faces, %s junction pairs merged; %s evaluations on every copy; gentle pull %s tries, %s rescues, pieces %s" % (u.get("simulated_faces", "all"), u.get("simulated_junction_merges"), u.get("evaluations_all_copies"), u.get("gentle_evaluations"), u.get("gentle_rescues"), u.get("piece_pull")))' "$work/u.json")"
  printf "%-22s %s\n" "" \
    "$(python3 -c 'import json,sys; u = json.load(open(sys.argv[1])); print("feasible %s; verified %s at %s mm: stretch %s (optimised %s), %s cuts restored; tortuosity %.3f" % (u.get("feasible"), u.get("verified"), u.get("verified_edge_mm"), u.get("verified_max_stretch"), u.get("max_stretch"), u.get("restored_cuts"), u.get("tortuosity", 0)))' "$work/u.json")"
done
