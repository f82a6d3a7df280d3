#!/usr/bin/env bash
# `flexmold repair` on the three defective development meshes (../shared/meshes/defective, closed
# but self-intersecting) at 120 mm, and the rebuild of a ~100K-face scan (wingnut Loop-subdivided
# twice by the check bench's make_dense_mesh; the smoothing removes its self-intersections, so
# --rebuild forces the level-set path), and the same scan split without smoothing (it keeps its
# self-intersections, so repair cuts and patches them). Each run prints wall time, CPU time and peak memory, then
# the before/after counts, volumes, faces and deviation.
# Target (issue 20): a 100K-face scan at 120 mm in under 20 s and 2 GB on 2 cores.
#   bench/planner/repair/repair_bench.sh [BUILD_DIR]
#   (needs the targets flexmold and make_dense_mesh: ninja -C BUILD_DIR flexmold make_dense_mesh)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/../../.." && pwd)"
build="${1:-$here/build}"
defective="$here/../shared/meshes/defective"
[ -d "$defective" ] || { echo "repair_bench: $defective is absent; nothing to measure" >&2; exit 1; }
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

run() {
  local name="$1" mesh="$2"
  shift 2
  /usr/bin/time -f "$name: %e s wall, %U s user, %S s system, %M KB peak RSS" \
    "$build/planner/flexmold" repair "$mesh" -o "$work/$name.ply" --size-mm 120 "$@" > "$work/$name.txt"
  grep -E "before:|after:|volume|deviation|changed: surface" "$work/$name.txt" | sed "s/^/  /"
  "$build/planner/flexmold" check "$work/$name.ply" --units mm > /dev/null && echo "  $name: the result passes check"
}

for mesh in "$defective"/*.obj; do run "$(basename "$mesh" .obj)" "$mesh"; done
"$build/bench/planner/check/make_dense_mesh" "$defective/wingnut.obj" "$work/wingnut_dense.ply" 90000
run wingnut_dense "$work/wingnut_dense.ply" --rebuild
# A ~100K-face scan that still self-intersects: wingnut with every triangle split into four
# twice (coplanar, so the folds stay): the cut-and-patch path at the size of the speed target.
"$build/bench/planner/check/make_dense_mesh" "$defective/wingnut.obj" "$work/wingnut_split.ply" 90000 2
run wingnut_split "$work/wingnut_split.ply"
