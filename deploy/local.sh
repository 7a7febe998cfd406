#!/usr/bin/env bash
# All N tiles of a map on this machine, JOBS at a time (xargs -P), then the mosaic.
# Usage: deploy/local.sh N JOBS SITE.toml TABLE.json OUT_DIR MAP.tif [map flags]
set -euo pipefail
if [ $# -lt 6 ]; then
  echo "usage: $0 N JOBS SITE.toml TABLE.json OUT_DIR MAP.tif [map flags]" >&2
  exit 1
fi
n="$1"; jobs="$2"; site="$3"; table="$4"; out="$5"; map="$6"; shift 6
here="$(cd "$(dirname "$0")" && pwd)"
seq 1 "$n" | xargs -P "$jobs" -I{} "$here/tile.sh" {} "$n" "$site" "$table" "$out" "$@"
"$here/mosaic.sh" "$n" "$out" "$map"
