#!/usr/bin/env bash
# Issue 20 §1, side by side in one run: `locomap map` and `locomap terrain` with 1 and 2
# threads, and the I/O floor: `gdal_translate` writing their finished outputs again with the
# same creation options (tiled 256 x 256, DEFLATE level 6, floating-point predictor, band
# interleaved) and the same threads. Median wall time of R runs each (release build).
# Usage: scripts/compare_writers.sh SITE.toml TABLE.json [RUNS] [WORKDIR] [LOCOMAP_BINARY]
set -euo pipefail
cd "$(dirname "$0")/.."
site="$1"; table="$2"; runs="${3:-3}"; work="${4:-/tmp/locomap-writers}"
bin="${5:-${CARGO_TARGET_DIR:-$PWD/target}/release/locomap}"
mkdir -p "$work"
dem=$(grep -E '^dem *=' "$site" | sed -E 's/.*"(.*)".*/\1/')
case "$dem" in /*) ;; *) dem="$(dirname "$site")/$dem" ;; esac
median() { sort -n | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
timed() { # runs the command R times, prints the median wall time [s]
  for _ in $(seq "$runs"); do /usr/bin/time -f "%e" "$@" 2>&1 >/dev/null | tail -1; done | median
}
co=(-co TILED=YES -co BLOCKXSIZE=256 -co BLOCKYSIZE=256 -co COMPRESS=DEFLATE -co ZLEVEL=6
    -co PREDICTOR=3 -co INTERLEAVE=BAND)
echo "machine: $(nproc) cores, $(uname -r); DEM $dem"
for t in 1 2; do
  m=$(timed "$bin" -q map --site "$site" --table "$table" --out "$work/map_$t.tif" --threads "$t")
  mg=$(timed gdal_translate -q "${co[@]}" -co NUM_THREADS=$t "$work/map_$t.tif" "$work/map_gt.tif")
  tr=$(timed "$bin" -q terrain --dem "$dem" --out "$work/terrain_$t.tif" --threads "$t")
  tg=$(timed gdal_translate -q "${co[@]}" -co NUM_THREADS=$t "$work/terrain_$t.tif" "$work/terrain_gt.tif")
  echo "threads $t: map $m s (gdal_translate of it $mg s, ratio $(echo "$m / $mg" | bc -l | cut -c1-4)); terrain $tr s (gdal_translate $tg s, ratio $(echo "$tr / $tg" | bc -l | cut -c1-4))"
done
cmp "$work/map_1.tif" "$work/map_2.tif" && cmp "$work/terrain_1.tif" "$work/terrain_2.tif" \
  && echo "1 and 2 threads: byte-identical map and terrain"
