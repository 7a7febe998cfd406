#!/usr/bin/env bash
# Joins the N tiles that deploy/tile.sh wrote into OUT_DIR into one map (`locomap mosaic`,
# which checks that all N tiles of one map are there).
# Usage: deploy/mosaic.sh N OUT_DIR MAP.tif|MAP.cog [more `locomap mosaic` flags]
set -euo pipefail
if [ $# -lt 3 ]; then
  echo "usage: $0 N OUT_DIR MAP.tif [mosaic flags]" >&2
  exit 1
fi
n="$1"; out="$2"; map="$3"; shift 3
locomap="${LOCOMAP:-locomap}"
tiles=()
for i in $(seq 1 "$n"); do tiles+=("$out/tile_$i.tif"); done
exec "$locomap" -q mosaic --out "$map" "$@" "${tiles[@]}"
