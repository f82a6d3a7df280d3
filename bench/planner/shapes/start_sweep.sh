#!/usr/bin/env bash
# Issue 25's measurement: the unfold stage of one flexmold binary over patch layouts made once
# (so two binaries are compared on the same patches). For every mesh: patches (made with
# PATCHGEN_BIN, default FLEXMOLD, at SIZE_MM 60 and PATCHES 8 like the baseline plans), the final
# pieces and their stretch (optimised and verified), whether it is one piece within the limit,
# the unfold's wall and CPU time, and the starts that freed the pieces (border / extremity K).
#   bench/planner/shapes/start_sweep.sh FLEXMOLD OUT_DIR MESH...
# Patch layouts are kept in OUT_DIR/patches and reused when present; the unfold JSON goes to
# OUT_DIR/<mesh>.json. The last line gives the single-piece rate.
set -uo pipefail
bin="$1"; out="$2"; shift 2
patchgen_bin="${PATCHGEN_BIN:-$bin}"
size="${SIZE_MM:-60}"; patches="${PATCHES:-8}"; limit="${MAX_STRETCH:-1.5}"
mkdir -p "$out/patches"
printf "%-24s %7s %6s %8s %8s %4s %8s %8s  %s\n" mesh patches pieces stretch verified one wall_s cpu_s starts
one=0; runs=0
for mesh in "$@"; do
  name="$(basename "${mesh%.*}")"
  ply="$out/patches/$name.ply"
  if [[ ! -f "$ply" ]]; then
    "$patchgen_bin" patchgen "$mesh" --units auto --size-mm "$size" --patches "$patches" -o "$ply" \
      > "$out/patches/$name.log" 2>&1 || { echo "$name: patchgen failed"; rm -f "$ply"; continue; }
  fi
  rc=0
  /usr/bin/time -f "%e %U %S" -o "$out/$name.time" timeout "${UNFOLD_TIMEOUT_S:-1800}" \
    "$bin" unfold "$ply" -o "$out/$name.cut_layout.json" --json > "$out/$name.json" \
    2> "$out/$name.err" || rc=$?
  if ((rc != 0 && rc != 3)); then echo "$name: unfold failed or timed out (exit $rc)"; continue; fi
  read -r wall user sys < "$out/$name.time"
  line="$(python3 - "$out/$name.json" "$out/$name.cut_layout.json" "$name" "$wall" "$user" "$sys" "$limit" <<'PY'
import json, sys
u = json.load(open(sys.argv[1]))
layout = json.load(open(sys.argv[2]))
limit = float(sys.argv[7])
verified = u.get("verified_max_stretch") or 0
stretch = verified if u.get("verified") else u["max_stretch"]
one = int(u["pieces"] == 1 and stretch <= limit and u.get("feasible", True))
starts = layout.get("extraction_start", [])
print("%-24s %7d %6d %8.3f %8.3f %4d %8.1f %8.1f  %s" % (
    sys.argv[3], u["initial_patches"], u["pieces"], u["max_stretch"], verified, one,
    float(sys.argv[4]), float(sys.argv[5]) + float(sys.argv[6]), ",".join(starts) or "-"))
PY
)"
  echo "$line"
  runs=$((runs + 1))
  [[ "$(awk '{print $6}' <<< "$line")" == 1 ]] && one=$((one + 1))
done
echo "single-piece within $limit: $one of $runs meshes"
