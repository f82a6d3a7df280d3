#!/usr/bin/env bash
# `flexmold check` on large closed meshes, timed with the self-intersection test included:
#   curved: the bundled spot, Loop-subdivided to >= 1M triangles;
#   flat:   spot Loop-subdivided to a quarter of that, then every triangle split into four
#           coplanar ones at its edge midpoints (issue 18: a scan cut flat, a CAD export);
#   box:    a 100 mm cube whose sides are grids of >= 1.19M triangles in all (exactly coplanar
#           and axis-aligned, like a support's base).
# Target (issues 2 and 18): <= 3 s and < 1 GB on 2 cores for each, flat as fast as curved.
#   bench/planner/check/check_bench.sh [BUILD_DIR]
#   (needs the targets flexmold and make_dense_mesh)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/../../.." && pwd)"
build="${1:-$here/build}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
make="$build/bench/planner/check/make_dense_mesh"
"$make" "$here/data/samples/spot.obj" "$work/curved.ply" 1000000
"$make" "$here/data/samples/spot.obj" "$work/flat.ply" 1000000 1
"$make" box "$work/box.ply" 1190000
for mesh in curved flat box; do
  units=(--size-mm 120)
  [ "$mesh" = box ] && units=(--units mm)
  for run in 1 2 3; do
    /usr/bin/time -f "$mesh run $run: %e s wall, %U s user, %M KB peak RSS" \
      "$build/planner/flexmold" check "$work/$mesh.ply" "${units[@]}" > "$work/out.txt" || true
  done
  grep -E "faces|self-intersections" "$work/out.txt" | grep -v warning
done
