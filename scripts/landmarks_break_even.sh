#!/usr/bin/env bash
# Landmarks (ALT) for a batch of routes (issue 34 §3): plans the same N random legs on one map
# with 0 and with each landmark count given, and prints per run the map read, the landmarks'
# preprocessing, the legs' planning (wall seconds as `locomap plan` reports them), the nodes
# the legs expanded, and the break-even count of legs (preprocessing ÷ the planning time each
# leg saves). The legs are uniform in the map's extent (Python's random with a fixed seed),
# snapped to passable ground.
# Usage: scripts/landmarks_break_even.sh MAP N_LEGS [LOCOMAP_BINARY] [COUNTS...]
set -euo pipefail
map="$1"; legs="$2"; bin="${3:-locomap}"; shift 3 || shift $#
counts=("${@:-4 8 16}")
work="$(mktemp -d)"; trap 'rm -rf "$work"' EXIT
read -r minx miny maxx maxy < <(gdalinfo -json "$map" | python3 -c '
import json, sys
d = json.load(sys.stdin)["cornerCoordinates"]
print(d["lowerLeft"][0], d["lowerLeft"][1], d["upperRight"][0], d["upperRight"][1])')
python3 - "$legs" "$minx" "$miny" "$maxx" "$maxy" > "$work/legs.csv" <<'PY'
import random, sys
n, x0, y0, x1, y1 = int(sys.argv[1]), *map(float, sys.argv[2:])
rng = random.Random(34)
inset = lambda a, b: (a + (b - a) * 0.05, b - (b - a) * 0.05)
(ax, bx), (ay, by) = inset(x0, x1), inset(y0, y1)
print("name,from_x,from_y,to_x,to_y")
for i in range(n):
    p = [rng.uniform(ax, bx), rng.uniform(ay, by), rng.uniform(ax, bx), rng.uniform(ay, by)]
    print(f"leg{i}," + ",".join(f"{v:.1f}" for v in p))
PY
run() {
  "$bin" plan --map "$map" --routes "$work/legs.csv" --grid --snap --landmarks "$1" \
    --out "$work/r$1.geojson" 2>"$work/t$1.txt" >/dev/null || true
}
run 0
for c in ${counts[@]}; do run "$c"; done
python3 - "$work" "$legs" 0 ${counts[@]} <<'PY'
import csv, re, sys
work, n, counts = sys.argv[1], int(sys.argv[2]), [int(c) for c in sys.argv[3:]]
print(f"| landmarks | read | preprocessing | {n} legs | nodes expanded | Σ cost | break-even legs |")
print("|---:|---:|---:|---:|---:|---:|---:|")
base = None
for c in counts:
    t = open(f"{work}/t{c}.txt").read()
    read = float(re.search(r"map read in ([\d.]+) s", t).group(1))
    pre = re.search(r"landmarks chosen in ([\d.]+) s", t)
    pre = float(pre.group(1)) if pre else 0.0
    legs = float(re.search(r"planned in ([\d.]+) s", t).group(1))
    rows = [r for r in csv.DictReader(open(f"{work}/r{c}_summary.csv")) if r["status"] == "ok"]
    nodes = sum(int(r["expanded_nodes"]) for r in rows)
    cost = sum(float(r["cost"]) for r in rows)
    if base is None:
        base, even = legs, "—"
    else:
        saved = (base - legs) / n
        even = f"{pre / saved:.1f}" if saved > 0 else "never"
    print(f"| {c} | {read:.2f} s | {pre:.2f} s | {legs:.2f} s | {nodes} | {cost:.3f} | {even} |")
PY
