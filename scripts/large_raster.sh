#!/usr/bin/env bash
# Memory and time of `locomap terrain` and `locomap map` on a 20 000 x 20 000 raster (issue 6/8):
# the demo site upsampled 20x (0.1 m cells), then both commands under /usr/bin/time -v.
# Usage: scripts/large_raster.sh [WORKDIR] [LOCOMAP_BINARY]
set -euo pipefail
cd "$(dirname "$0")/.."
work="${1:-/tmp/locomap-large}"
bin="${2:-${CARGO_TARGET_DIR:-$HOME/.cache/locomap-target}/release/locomap}"
mkdir -p "$work"
size=20000
if [ ! -f "$work/dem.tif" ]; then
  gdal_translate -q -outsize $size $size -r bilinear -co TILED=YES -co COMPRESS=DEFLATE \
    -co BIGTIFF=YES rasters/seetal/dem.tif "$work/dem.tif"
  gdal_translate -q -outsize $size $size -r nearest -co TILED=YES -co COMPRESS=DEFLATE \
    -co BIGTIFF=YES rasters/seetal/land_cover.tif "$work/land_cover.tif"
fi
sed -e 's|^dem = .*|dem = "dem.tif"|' -e 's|^land_cover = .*|land_cover = "land_cover.tif"|' \
  rasters/seetal/site.toml > "$work/site.toml"
for cmd in "terrain --dem $work/dem.tif --out $work/terrain.tif" \
           "map --site $work/site.toml --table cost_tables/tracked/cost_table.json --out $work/layers.tif"; do
  echo "== locomap $cmd"
  /usr/bin/time -v "$bin" $cmd 2>&1 | grep -E "Elapsed|Maximum resident|Percent of CPU|error" || true
  ls -la "$work"/*.tif
done
