#!/usr/bin/env bash
# Issue 23's real cases, too slow for ctest (the Unfolder alone takes 20 s on the knight and
# minutes on spot): the knight at 100 mm and spot at 120 mm get a cut layout from `flexmold plan`
# (kept in WORK_DIR and reused), then moldgen_probe builds the mold with MoldGen's self-check
# reported and probes every cut independently. Fails (exit 2) unless, for every case, the mold
# has one component per layout piece within 5 % of its expected volume, the self-check passed
# and the independent probe found every cut open.
#   bench/planner/moldgen/moldgen_cases.sh [BUILD_DIR] [WORK_DIR]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/../../.." && pwd)"
build="${1:-$here/build}"
work="${2:-$(mktemp -d)}"
meshes="${FLEXCAST_MESHES:-$here/../shared/meshes}"
status=0
run_case() {  # NAME MESH SIZE_MM
  local dir="$work/$1"
  mkdir -p "$dir"
  if [[ ! -s "$dir/cut_layout.json" ]]; then
    # plan stops after the layout if MoldGen refuses the mold (exit 2); the layout is what we need.
    "$build/planner/flexmold" plan "$2" --size-mm "$3" -o "$dir" > "$dir/plan.log" 2>&1 || true
    [[ -s "$dir/cut_layout.json" ]] || { echo "$1: no cut layout (see $dir/plan.log)"; status=2; return; }
  fi
  echo "== $1 at $3 mm"
  if ! /usr/bin/time -f "$1: %e s wall, %M KB peak RSS" "$build/bench/planner/moldgen/moldgen_probe" \
      "$dir/cut_layout.json" "$2"; then
    echo "$1: FAILED"
    status=2
  fi
}
run_case knight "$meshes/decimated-knight.off" 100
run_case spot "$here/data/samples/spot.obj" 120
exit $status
