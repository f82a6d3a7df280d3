#!/usr/bin/env bash
# Smoke test of `./flexcast demo` at a small size: tools/demo.sh (what `./flexcast demo` runs once
# the packages are installed and the tree is built) on the bundled sample, with one replica, one
# mold and a 50-line support, planned smaller (60 mm) from fewer patches (8), into a scratch folder.
# It must exit 0 (the batch reached Complete on the simulated cell), leave the job folder with its
# report, and print the summary from the devices' own logs: a support printed, at least one shot
# poured, the table homed and rocked.
#   demo_smoke_test.sh BUILD_DIR
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="$1"
out="$(mktemp -d "${TMPDIR:-/tmp}/flexcast-demo-smoke-XXXXXX")"
trap 'rm -rf "$out"' EXIT
fail() {
  echo "demo smoke test: $*" >&2
  echo "--- demo output" >&2
  cat "$out/demo.log" >&2 || true
  exit 1
}
code=0
DEMO_OUT="$out/demo" DEMO_REPLICAS=1 DEMO_MOLDS=1 DEMO_GCODE_LINES=50 \
  DEMO_SIZE_MM=60 DEMO_PLAN_ARGS="--patches 8" \
  "$here/tools/demo.sh" "$build" > "$out/demo.log" 2>&1 || code=$?
[[ $code -eq 0 ]] || fail "tools/demo.sh exited $code"
for f in report.html recipe.json flexmold.stl support.gcode cut_layout.json; do
  [[ -s "$out/demo/job/$f" ]] || fail "the job folder has no $f"
done
[[ -s "$out/demo/cell/journal.sqlite" ]] || fail "the cell left no journal"
grep -q '^== summary' "$out/demo.log" || fail "no summary"
# The cell's support is the first 50 lines of the sliced file (+ M400 and heaters off).
support=$(grep -c . "$out/demo/cell_job/support.gcode")
[[ $support -ge 50 ]] || fail "the cell's support.gcode has $support lines, expected 50 and more"
shots=$(sed -n 's/^dispenser: \([0-9]*\) shots.*/\1/p' "$out/demo.log")
[[ -n "$shots" && "$shots" -ge 1 ]] || fail "no shot poured (dispenser line: '$shots')"
supports=$(sed -n 's/^printer  : .*(\([0-9]*\) supports of .*/\1/p' "$out/demo.log")
[[ -n "$supports" && "$supports" -ge 1 ]] || fail "no support printed (printer line: '$supports')"
moves=$(sed -n 's/^tilt     : \([0-9]*\) moves.*/\1/p' "$out/demo.log")
[[ -n "$moves" && "$moves" -ge 2 ]] || fail "the table did not home and rock (tilt line: '$moves')"
echo "demo smoke test: ok ($shots shots, $supports supports, $moves tilt moves)"
