#!/bin/bash
# The regime map (Fig. 3) as a Slurm job array: one shard per array task, each shard running its
# points in parallel on the task's cores (rayon), every point written atomically, so a requeued or
# resubmitted task resumes where it stopped. Merge when all tasks have finished:
#
#   sbatch --array=1-16 granular-crystal/slurm/regime-map.sbatch
#   granular-crystal regime-map merge results/regime-map-shards/shard-* --out results/regime-map
#
# or chained: jid=$(sbatch --parsable --array=1-16 granular-crystal/slurm/regime-map.sbatch)
#             sbatch --dependency=afterok:$jid --wrap \
#               "granular-crystal regime-map merge results/regime-map-shards/shard-* --out results/regime-map"
#
# Override the map with environment variables (sbatch --export=ALL,MASS=...,STIFF=...):
#SBATCH --job-name=regime-map
#SBATCH --cpus-per-task=4
#SBATCH --mem=2G
#SBATCH --time=01:00:00
#SBATCH --requeue
#SBATCH --output=regime-map-%A_%a.out
set -euo pipefail

MASS=${MASS:-log:0.01:10:24}
STIFF=${STIFF:-log:0.001:100:24}
SIZE=${SIZE:-70}
MATERIAL=${MATERIAL:-steel}
OUT=${OUT:-results/regime-map-shards}
BIN=${BIN:-granular-crystal}

: "${SLURM_ARRAY_TASK_ID:?submit as an array job: sbatch --array=1-N ...}"
: "${SLURM_ARRAY_TASK_COUNT:?submit as an array job: sbatch --array=1-N ...}"
export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}

# The shard number is the task id (the array must be 1..N, N = the task count).
"$BIN" --quiet regime-map \
  --mass-ratios "$MASS" --stiffness-ratios "$STIFF" \
  --size "$SIZE" --sphere-material "$MATERIAL" \
  --shard "${SLURM_ARRAY_TASK_ID}/${SLURM_ARRAY_TASK_COUNT}" \
  --no-figures \
  --out "$OUT/shard-${SLURM_ARRAY_TASK_ID}"
