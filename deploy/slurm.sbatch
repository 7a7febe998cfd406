#!/usr/bin/env bash
# The tiles of a map as a Slurm job array, one array task per tile, each calling deploy/tile.sh.
# Submit (N tiles; the mosaic runs once every tile succeeded):
#   jid=$(sbatch --parsable --array=1-$N deploy/slurm.sbatch $N site.toml table.json tiles/)
#   sbatch --dependency=afterok:$jid --wrap "deploy/mosaic.sh $N tiles/ map.tif"
# Each task needs the site config, its rasters (shared paths or /vsis3/...) and the table.
#SBATCH --job-name=locomap-tiles
#SBATCH --array=1-8
#SBATCH --cpus-per-task=2
#SBATCH --mem=2G
#SBATCH --time=01:00:00
set -euo pipefail
n="$1"; site="$2"; table="$3"; out="$4"; shift 4
exec deploy/tile.sh "$SLURM_ARRAY_TASK_ID" "$n" "$site" "$table" "$out" --threads "${SLURM_CPUS_PER_TASK:-1}" "$@"
