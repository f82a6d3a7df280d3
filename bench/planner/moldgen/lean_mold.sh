#!/usr/bin/env bash
# Lean mold meshes (issue 18) on spot at 120 mm, run by hand (minutes of MoldGen each): the mold at
# full resolution (tolerance 0: every voxel's triangles), then at each tolerance given (mm, default
# 0.05, MoldGen's default), every one measured by lean_mold_bench (faces, STL and 3MF MB, MoldGen
# s, closed and manifold, MoldGen's self-check) under /usr/bin/time (peak memory), the bounded ones
# also for their sampled distance to the full mold both ways. Targets: <= 600 K faces, <= 30 MB
# STL, both distances <= 0.05 mm.
#   bench/planner/moldgen/lean_mold.sh [BUILD_DIR] [WORK_DIR] [TOLERANCE_MM...]
# The cut layout comes from `flexmold plan` (kept in WORK_DIR/spot and reused); a full-resolution
# mold of that layout already in WORK_DIR/t0/flexmold.stl is reused.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/../../.." && pwd)"
build="${1:-$here/build}"
work="${2:-$(mktemp -d)}"
shift $(($# < 2 ? $# : 2))
tolerances=("${@:-0.05}")
mesh="$here/data/samples/spot.obj"
bench="$build/bench/planner/moldgen/lean_mold_bench"
mkdir -p "$work/spot"
if [[ ! -s "$work/spot/cut_layout.json" ]]; then
  "$build/planner/flexmold" plan "$mesh" --size-mm 120 -o "$work/spot" > "$work/spot/plan.log" 2>&1 || true
  [[ -s "$work/spot/cut_layout.json" ]] || { echo "no cut layout (see $work/spot/plan.log)"; exit 2; }
fi
status=0
run() {  # TOLERANCE_MM [FULL_MOLD]
  echo "== spot at 120 mm, tolerance $1 mm"
  /usr/bin/time -f "%e s wall, %U s user, %M KB peak RSS" \
    "$bench" "$work/spot/cut_layout.json" "$mesh" "$1" "$work/t$1" "${@:2}" || status=2
}
[[ -s "$work/t0/flexmold.stl" ]] || run 0
for t in "${tolerances[@]}"; do run "$t" "$work/t0/flexmold.stl"; done
exit $status
