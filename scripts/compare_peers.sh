#!/usr/bin/env bash
# Side by side on one single-band isotropic cost raster, 8 neighbours, early stopping for
# every tool (issue 18 §3): `locomap plan --grid` (whole process; the grid route, as the peers return), scikit-image MCP_Geometric with
# `ends` (find_costs + traceback, and the whole Python process), GRASS r.cost with
# stop_coordinates (r.cost alone, and the whole grass --exec session with the import).
# Installs its peers: scikit-image, rasterio (PyPI) into a venv, grass-core (Debian).
# Usage: scripts/compare_peers.sh [SIZE] [WORKDIR] [LOCOMAP_BINARY]
set -euo pipefail
cd "$(dirname "$0")/.."
size="${1:-4000}"
work="${2:-/tmp/locomap-peers}"
bin="${3:-${CARGO_TARGET_DIR:-$PWD/target}/release/locomap}"
mkdir -p "$work"
venv="$work/venv"
if [ ! -x "$venv/bin/python" ]; then
  python3 -m venv "$venv"
  "$venv/bin/pip" -q install numpy scikit-image rasterio
fi
if ! command -v grass >/dev/null; then
  sudo_=""; [ "$(id -u)" = 0 ] || sudo_=sudo
  $sudo_ apt-get install -y -q grass-core >/dev/null
fi
raster="$work/iso_$size.tif"
# The raster: a base cost per 16 x 16 block in [0.1, 0.8) plus noise, 2 % cells of cost 1
# (the astar bench's structure, one band), 2 m cells in EPSG:32633.
"$venv/bin/python" - "$size" "$raster" <<'PY'
import sys, numpy as np, rasterio
from rasterio.transform import from_origin
n, out = int(sys.argv[1]), sys.argv[2]
rng = np.random.default_rng(1)
base = rng.uniform(0.1, 0.8, size=(n // 16 + 1, n // 16 + 1))
c = np.kron(base, np.ones((16, 16)))[:n, :n] + rng.uniform(0, 0.05, size=(n, n))
c[rng.uniform(size=(n, n)) < 0.02] = 1.0
with rasterio.open(out, "w", driver="GTiff", width=n, height=n, count=1, dtype="float32",
                   crs="EPSG:32633", transform=from_origin(500000, 5200000 + 2 * n, 2, 2),
                   tiled=True, compress="deflate") as d:
    d.write(c.astype(np.float32), 1)
PY
# Start and goal: cell (1, 1) and cell (n-2, n-2), as cell centres.
x0=$((500000 + 3)); y0=$((5200000 + 2 * size - 3))
x1=$((500000 + 2 * (size - 2) + 1)); y1=$((5200000 + 2 * 2 - 1))
secs() { /usr/bin/time -f "%e %M" "$@" 2>&1 >/dev/null | tail -1; }
echo "raster $size x $size, from ($x0, $y0) to ($x1, $y1)"
echo "== locomap plan (whole process)"
/usr/bin/time -f "wall %e s, max RSS %M KiB" "$bin" plan --map "$raster" --grid --from "$x0,$y0" --to "$x1,$y1" --json --out "$work/locomap.geojson"
echo "== scikit-image MCP_Geometric (ends = the goal)"
/usr/bin/time -f "whole process: wall %e s, max RSS %M KiB" "$venv/bin/python" - "$raster" "$size" <<'PY'
import sys, time, numpy as np, rasterio
from skimage.graph import MCP_Geometric
with rasterio.open(sys.argv[1]) as d:
    c = d.read(1).astype(np.float64)
n = int(sys.argv[2])
t = time.perf_counter()
m = MCP_Geometric(c, fully_connected=True, sampling=(2.0, 2.0))
cum, _ = m.find_costs([(1, 1)], ends=[(n - 2, n - 2)], find_all_ends=True)
path = m.traceback((n - 2, n - 2))
print(f"find_costs + traceback: {time.perf_counter() - t:.2f} s, cost {cum[n - 2, n - 2]:.3f}, {len(path)} cells")
PY
echo "== GRASS r.cost (stop_coordinates = the goal)"
/usr/bin/time -f "whole grass session (import + r.cost): wall %e s, max RSS %M KiB" \
  grass --tmp-location "$raster" --exec bash -c "
    r.in.gdal --quiet input='$raster' output=c &&
    g.region raster=c &&
    s=\$(date +%s.%N) &&
    r.cost --quiet input=c output=cum start_coordinates=$x0,$y0 stop_coordinates=$x1,$y1 &&
    e=\$(date +%s.%N) &&
    echo \"r.cost: \$(awk -v s=\$s -v e=\$e 'BEGIN{printf \"%.2f\", e - s}') s, cost at goal \$(r.what map=cum coordinates=$x1,$y1 | cut -d'|' -f4) (r.cost's units: cost per cell, so 1/2 of locomap's per-metre cost on 2 m cells)\"
  " 2>&1 | grep -v "^Starting\|^Cleaning\|^Creating\|^Executing\|^Welcome\|^$"
