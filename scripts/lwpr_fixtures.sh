#!/usr/bin/env bash
# Writes tests/fixtures/models/lwpr_library.json with the reference LWPR library (C).
# Usage: scripts/lwpr_fixtures.sh LWPR_SOURCE_DIR
#   LWPR_SOURCE_DIR: a checkout of github.com/miquelramirez/lwpr-lite (commit eb9f0ff; the
#   library's core sources, unchanged from Klanke, Vijayakumar & Schaal's LWPR 1.2).
set -euo pipefail
src="${1:?usage: $0 LWPR_SOURCE_DIR}"
here="$(cd "$(dirname "$0")/.." && pwd)"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
gcc -O2 -I"$src/include" -I"$src/include/lwpr/core" \
  "$here/scripts/lwpr_fixtures.c" \
  "$src/src/lwpr/core/lwpr.c" "$src/src/lwpr/core/lwpr_aux.c" \
  "$src/src/lwpr/core/lwpr_math.c" "$src/src/lwpr/core/lwpr_mem.c" \
  -lm -o "$tmp/lwpr_fixtures"
"$tmp/lwpr_fixtures" > "$here/tests/fixtures/models/lwpr_library.json"
echo "wrote tests/fixtures/models/lwpr_library.json"
