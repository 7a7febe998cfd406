#!/usr/bin/env bash
# One tile of a layered cost map: `locomap map --tile I/N`, written as $OUT_DIR/tile_<I>.tif.
# The same script runs under every engine (deploy/local.sh, deploy/slurm.sbatch,
# deploy/k8s-job.yaml); see docs/scale.md.
# Usage: deploy/tile.sh I N SITE.toml TABLE.json OUT_DIR [more `locomap map` flags]
# Rasters can be paths or GDAL virtual file systems (/vsis3/..., /vsicurl/...) in the site config.
set -euo pipefail
if [ $# -lt 5 ]; then
  echo "usage: $0 I N SITE.toml TABLE.json OUT_DIR [map flags]" >&2
  exit 1
fi
i="$1"; n="$2"; site="$3"; table="$4"; out="$5"; shift 5
locomap="${LOCOMAP:-locomap}"
mkdir -p "$out"
exec "$locomap" -q map --site "$site" --table "$table" --tile "$i/$n" \
  --out "$out/tile_$i.tif" --preview "$out/tile_$i.png" "$@"
