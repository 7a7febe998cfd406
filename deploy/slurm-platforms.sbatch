#!/usr/bin/env bash
# The platforms of a run config as a Slurm job array, one array task per platform
# (`locomap run --platform NAME`), then the report once every platform succeeded.
# Submit (from the folder the run config's relative paths and OUT are relative to):
#   n=$(locomap run --config run.toml --list-platforms | wc -l)
#   jid=$(sbatch --parsable --array=1-$n deploy/slurm-platforms.sbatch run.toml out/)
#   sbatch --dependency=afterok:$jid deploy/slurm-platforms.sbatch run.toml out/
# As an array task (SLURM_ARRAY_TASK_ID set) it runs platform K of the config's list; submitted
# without --array it writes the report (`run --report-only`). The result equals one `locomap run`.
#SBATCH --job-name=locomap-platforms
#SBATCH --cpus-per-task=2
#SBATCH --mem=4G
#SBATCH --time=02:00:00
set -euo pipefail
if [ $# -lt 2 ]; then
  echo "usage: $0 RUN.toml OUT_DIR [more \`locomap run\` flags]" >&2
  exit 1
fi
cfg="$1"; out="$2"; shift 2
locomap="${LOCOMAP:-locomap}"
if [ -z "${SLURM_ARRAY_TASK_ID:-}" ]; then
  exec "$locomap" -q run --config "$cfg" --out "$out" --report-only "$@"
fi
name="$("$locomap" run --config "$cfg" --list-platforms | sed -n "${SLURM_ARRAY_TASK_ID}p")"
if [ -z "$name" ]; then
  echo "$0: array task $SLURM_ARRAY_TASK_ID: $cfg has fewer platforms" >&2
  exit 1
fi
exec "$locomap" -q run --config "$cfg" --out "$out" --platform "$name" "$@"
