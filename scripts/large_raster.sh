#!/usr/bin/env bash
# Memory and time of `locomap terrain`, `locomap map` and `locomap plan --quantise` (corner to
# corner) on a 20 000 x 20 000 raster (issues 6/8, 18 §4): the demo site upsampled 20x (0.1 m
# cells), then each command under /usr/bin/time -v.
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
# Corner to corner: 3 cells in from the north-west and the south-east corners of the grid.
read -r x0 y1 x1 y0 < <(gdalinfo "$work/layers.tif" | awk '/Upper Left/{gsub(/[(),]/," ");ulx=$3;uly=$4}
  /Lower Right/{gsub(/[(),]/," ");lrx=$3;lry=$4} END{printf "%.2f %.2f %.2f %.2f\n", ulx+0.35, uly-0.35, lrx-0.35, lry+0.35}')
echo "== locomap plan --quantise from ($x0, $y1) to ($x1, $y0)"
/usr/bin/time -v "$bin" plan --map "$work/layers.tif" --grid --quantise --snap --from "$x0,$y1" --to "$x1,$y0" \
  --json --out "$work/route.geojson" 2>&1 | grep -E "Elapsed|Maximum resident|Percent of CPU|error|expanded" || true
