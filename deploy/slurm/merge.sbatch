#!/usr/bin/env bash
# The merge step of a sharded quadcog run, submitted by deploy/slurm/submit
# with --dependency=afterok on the array: joins $QUADCOG_OUT/shard-* into
# $QUADCOG_OUT/merged, the files the unsharded command writes.
#SBATCH --job-name=quadcog-merge
#SBATCH --cpus-per-task=1
#SBATCH --output=quadcog-merge-%j.out
set -euo pipefail
quadcog=${QUADCOG:-quadcog}
out=${QUADCOG_OUT:-quadcog-run}
exec "$quadcog" merge "$out"/shard-* --out "$out/merged"
