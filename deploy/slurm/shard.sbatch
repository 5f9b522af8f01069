#!/usr/bin/env bash
# One task of a sharded quadcog run (docs/scale-out.md): task K of an array
# of N runs `quadcog ARGS... --shard auto/N --out $QUADCOG_OUT/shard-K`,
# K from SLURM_ARRAY_TASK_ID (quadcog reads it), N from the array's size.
#
#   sbatch --array=0-9 deploy/slurm/shard.sbatch campaign --cases 300 --seed 7
#
# Environment: QUADCOG (the binary; default: quadcog on PATH), QUADCOG_OUT
# (the run's folder; default: quadcog-run). deploy/slurm/submit adds the
# merge as a dependent job.
#SBATCH --job-name=quadcog-shard
#SBATCH --cpus-per-task=2
#SBATCH --output=quadcog-shard-%A_%a.out
set -euo pipefail
: "${SLURM_ARRAY_TASK_ID:?submit as an array: sbatch --array=0-(N-1) ...}"
: "${SLURM_ARRAY_TASK_COUNT:?submit as an array: sbatch --array=0-(N-1) ...}"
quadcog=${QUADCOG:-quadcog}
out=${QUADCOG_OUT:-quadcog-run}
# The array must be 0..N-1 for auto/N to name every shard once.
if [ "${SLURM_ARRAY_TASK_MIN:-0}" != 0 ] || [ "${SLURM_ARRAY_TASK_MAX:-}" != $((SLURM_ARRAY_TASK_COUNT - 1)) ]; then
    echo "error: the array must be 0-$((SLURM_ARRAY_TASK_COUNT - 1)) (got ${SLURM_ARRAY_TASK_MIN:-?}-${SLURM_ARRAY_TASK_MAX:-?})" >&2
    exit 2
fi
mkdir -p "$out"
exec "$quadcog" "$@" --shard "auto/$SLURM_ARRAY_TASK_COUNT" --out "$out/shard-$SLURM_ARRAY_TASK_ID"
