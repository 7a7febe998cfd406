#!/usr/bin/env bash
# Installs what locomap's build needs on Debian/Ubuntu: a Rust toolchain (must be present),
# pkg-config, GDAL's development files (libgdal-dev, which brings PROJ) and SQLite's (libsqlite3-dev). As root it runs apt;
# otherwise it prints the exact command to run.
# With --test (what `make test` runs) it also installs what the engine tests drive: Slurm and
# munge (a one-node cluster started by cli/tests/slurm.rs), buildah (an image built and run by
# cli/tests/image.rs), zip (a /vsizip/ site), and kubernetes-validate from PyPI in a venv under
# ${LOCOMAP_TOOLS:-~/.cache/locomap-tools} (the Kubernetes schema check). Without root those
# tests say they are skipped; under CI (LOCOMAP_REQUIRE_ENGINES=1) they fail instead.
set -euo pipefail
test_tools=0
[ "${1:-}" = "--test" ] && test_tools=1

if ! command -v cargo >/dev/null 2>&1; then
  echo "locomap setup: cargo not found. Install Rust first: https://rustup.rs (then re-run)." >&2
  exit 1
fi

missing=()
command -v pkg-config >/dev/null 2>&1 || missing+=(pkg-config)
if ! pkg-config --exists gdal 2>/dev/null; then missing+=(libgdal-dev); fi
# rusqlite (rosbag2 .db3 bags) links the system SQLite, the one GDAL uses: a second, bundled
# copy would interpose GDAL's sqlite3 symbols with other compile options (GeoPackage breaks).
if ! pkg-config --exists sqlite3 2>/dev/null; then missing+=(libsqlite3-dev); fi
command -v gdalinfo >/dev/null 2>&1 || missing+=(gdal-bin)
if [ "$test_tools" = 1 ]; then
  command -v slurmctld >/dev/null 2>&1 || missing+=(slurm-wlm)
  command -v munged >/dev/null 2>&1 || missing+=(munge)
  command -v buildah >/dev/null 2>&1 || missing+=(buildah)
  command -v zip >/dev/null 2>&1 || missing+=(zip)
  python3 -m venv --help >/dev/null 2>&1 || missing+=(python3-venv)
fi

if [ ${#missing[@]} -gt 0 ]; then
  if [ "$(id -u)" = "0" ]; then
    echo "locomap setup: installing ${missing[*]}"
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${missing[@]}"
  else
    echo "locomap setup: missing ${missing[*]}. Run:" >&2
    echo "  sudo apt-get update && sudo apt-get install -y ${missing[*]}" >&2
    exit 1
  fi
fi
if [ "$test_tools" = 1 ]; then
  tools="${LOCOMAP_TOOLS:-$HOME/.cache/locomap-tools}"
  if [ ! -x "$tools/bin/kubernetes-validate" ]; then
    echo "locomap setup: kubernetes-validate into $tools"
    python3 -m venv "$tools"
    "$tools/bin/pip" install -q --disable-pip-version-check kubernetes-validate==1.37.0
  fi
fi
echo "locomap setup: GDAL $(pkg-config --modversion gdal), $(cargo --version)"
