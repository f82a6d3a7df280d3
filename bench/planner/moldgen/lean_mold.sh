#!/usr/bin/env bash
# Lean mold meshes (issue 18) on spot at 120 mm, run by hand (minutes of MoldGen each): the mold at
# full resolution (adaptivity 0), then at each adaptivity given, every one measured by
# lean_mold_bench (faces, STL and 3MF MB, MoldGen s, closed and manifold, MoldGen's self-check)
# under /usr/bin/time (peak memory), the adaptive ones also for their sampled distance to the full
# mold both ways. Targets: <= 600 K faces, <= 30 MB STL, both distances <= 0.05 mm.
#   bench/planner/moldgen/lean_mold.sh [BUILD_DIR] [WORK_DIR] [ADAPTIVITY...]
# The cut layout comes from `flexmold plan` (kept in WORK_DIR/spot and reused).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/../../.." && pwd)"
build="${1:-$here/build}"
work="${2:-$(mktemp -d)}"
shift $(($# < 2 ? $# : 2))
adaptivities=("${@:-0.02}")
mesh="$here/data/samples/spot.obj"
bench="$build/bench/planner/moldgen/lean_mold_bench"
mkdir -p "$work/spot"
if [[ ! -s "$work/spot/cut_layout.json" ]]; then
  "$build/planner/flexmold" plan "$mesh" --size-mm 120 -o "$work/spot" > "$work/spot/plan.log" 2>&1 || true
  [[ -s "$work/spot/cut_layout.json" ]] || { echo "no cut layout (see $work/spot/plan.log)"; exit 2; }
fi
status=0
run() {  # ADAPTIVITY [FULL_MOLD]
  echo "== spot at 120 mm, adaptivity $1"
  /usr/bin/time -f "%e s wall, %U s user, %M KB peak RSS" \
    "$bench" "$work/spot/cut_layout.json" "$mesh" "$1" "$work/a$1" "${@:2}" || status=2
}
[[ -s "$work/a0/flexmold.stl" ]] || run 0
for a in "${adaptivities[@]}"; do run "$a" "$work/a0/flexmold.stl"; done
exit $status
