#!/usr/bin/env bash
# The demo's main job, run by `./flexcast demo` after the build:
#  1. plan the FlexMold of the bundled sample (data/samples/spot.obj, public domain) scaled to
#     120 mm: check, patches, cut optimisation, mold, support + G-code, recipe, report;
#  2. run a batch of replicas on the simulated workcell with the batch daemon celld: cellsim at a
#     high time scale behind the real wire protocols, the real drivers, the SQLite journal, an
#     automatic operator for the hand steps, all driven through cellctl; then a summary.
# The full support is a print of hours (plan's summary gives its time); the cell's job folder
# carries its first DEMO_GCODE_LINES lines as the support, so the batch takes a minute.
# Leaves the job folder in out/demo/job (open report.html) and the cell's state and device logs
# in out/demo/cell. Environment: DEMO_REPLICAS (default 4), DEMO_MOLDS (default 2),
# DEMO_GCODE_LINES (default 400), DEMO_OUT (default out/demo; the smoke test uses a scratch folder),
# DEMO_SIZE_MM (default 120), DEMO_PLAN_ARGS (extra `flexmold plan` options, default none; the
# smoke test plans smaller and coarser).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$here/build}"
out="${DEMO_OUT:-$here/out/demo}"
job="$out/job"
cell_job="$out/cell_job"
cell="$out/cell"
replicas="${DEMO_REPLICAS:-4}"
molds="${DEMO_MOLDS:-2}"
gcode_lines="${DEMO_GCODE_LINES:-400}"

echo "== 1. plan the FlexMold of spot.obj (resumable: a second demo reuses what is unchanged)"
# shellcheck disable=SC2086 # DEMO_PLAN_ARGS is a list of options
"$build/planner/flexmold" plan "$here/data/samples/spot.obj" --size-mm "${DEMO_SIZE_MM:-120}" -o "$job" \
  ${DEMO_PLAN_ARGS:-}

echo "== 2. a batch of $replicas good replicas with $molds molds on the simulated workcell (celld)"
rm -rf "$cell" "$cell_job"
mkdir -p "$cell_job"
cp "$job/recipe.json" "$job/flexmold.json" "$cell_job/"
{
  head -n "$gcode_lines" "$job/support.gcode"
  printf 'M400\nM104 S0\nM140 S0\n'
} > "$cell_job/support.gcode"
port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
"$build/cell/celld" --sim --state-dir "$cell" --time-scale 200 --auto-operator 30,0.2 \
  --listen "127.0.0.1:$port" > "$out/celld.log" 2>&1 &
celld_pid=$!
stop_cell() {
  kill -TERM "$celld_pid" 2>/dev/null && wait "$celld_pid" 2>/dev/null || true
  if [[ -f "$cell/endpoints.json" ]]; then
    kill -INT "$(python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["pid"])' "$cell/endpoints.json")" \
      2>/dev/null || true
  fi
}
trap stop_cell EXIT
cellctl=("$build/cell/cellctl/cellctl" --url "http://127.0.0.1:$port" --state-dir "$cell")
for _ in $(seq 300); do [[ -s "$cell/token" ]] && break; sleep 0.1; done
"${cellctl[@]}" wait --ready --timeout 30 || { echo "demo: celld did not start (see $out/celld.log)"; exit 1; }
"${cellctl[@]}" dry-run "$cell_job" --replicas "$replicas" --molds "$molds"
"${cellctl[@]}" submit "$cell_job" --replicas "$replicas" --molds "$molds"
"${cellctl[@]}" start
code=0
"${cellctl[@]}" wait --timeout 600 || code=$?


echo "== summary"
stop_cell
trap - EXIT
python3 - "$cell" "$cell_job" "$job" <<'PY'
import csv, json, os, sys
cell, cell_job, job = sys.argv[1:4]
def commands(path):
    out = []
    for line in open(path):
        line = line.split(";", 1)[0].strip()
        if line and not line.startswith(("M110", "M155", "M105")):
            out.append(line)
    return out
shots = list(csv.DictReader(open(os.path.join(cell, "dispenser_shots.csv"))))
moves = list(csv.DictReader(open(os.path.join(cell, "tilt_moves.csv"))))
poured = sum(float(s["a_ul"]) + float(s["b_ul"]) for s in shots) / 1000.0
recipe = json.load(open(os.path.join(job, "recipe.json")))
executed, support = commands(os.path.join(cell, "printer_executed.gcode")), commands(os.path.join(cell_job, "support.gcode"))
print(f"printer  : {len(executed)} G-code commands executed ({len(executed) / max(1, len(support)):.0f} supports of {len(support)})")
print(f"dispenser: {len(shots)} shots, {poured:.1f} ml of {recipe['resin']['name']} "
      f"({recipe['dispense']['shot_volume_ml']:.1f} ml a shot)")
print(f"tilt     : {len(moves)} moves (homing and rocking)")
print(f"journal  : {os.path.join(cell, 'journal.sqlite')}; job folder: {job} (open report.html)")
PY
exit "$code"
