#!/usr/bin/env bash
# The Unfolder over the procedural figurines (issue 25): writes COUNT figurines from FIRST_SEED
# and runs bench/planner/unfolder/unfold_bench.sh on them (patches, pieces, stretch, time per mesh),
# then prints the single-piece rate. UNFOLD_ARGS passes options to every unfold run.
#   bench/planner/shapes/figurine_sweep.sh [BUILD_DIR] [COUNT] [FIRST_SEED]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/../../.." && pwd)"
build="${1:-$here/build}"
count="${2:-20}"
first="${3:-1}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
"$build/bench/planner/shapes/make_figurines" --first-seed "$first" --count "$count" -o "$work"
"$here/bench/planner/unfolder/unfold_bench.sh" "$build" "$work"/figurine-*.off | tee "$work/table"
# One piece within the stretch limit (MAX_STRETCH, default the Unfolder's 1.5): a mesh line with
# 1 in the pieces column and the stretch column at most the limit.
awk -v n="$count" -v limit="${MAX_STRETCH:-1.5}" '$1 ~ /^figurine-/ && $4 ~ /^[0-9]+$/ {
    runs++; if ($4 == 1 && $6 <= limit) one++ }
  END { printf "single-piece within %.2f: %d of %d figurines (%d measured)\n", limit, one, n, runs }' \
  "$work/table"
