#!/bin/bash
# A large MR-SI ensemble as a Slurm job array: one shard per array task (members K-1, K-1+N, ...
# of shard K/N), each shard running its members in parallel on the task's cores (rayon), every
# member written atomically, so a requeued, preempted (SIGTERM: the run stops cleanly, exit 143)
# or resubmitted task resumes where it stopped. Merge when all tasks have finished:
#
#   sbatch --array=1-16 granular-crystal/slurm/ensemble.sbatch
#   granular-crystal ensemble merge results/ensemble-shards/shard-* --out results/ensemble
#
# or chained: jid=$(sbatch --parsable --array=1-16 granular-crystal/slurm/ensemble.sbatch)
#             sbatch --dependency=afterok:$jid --wrap \
#               "granular-crystal ensemble merge results/ensemble-shards/shard-* --out results/ensemble"
#
# Override the ensemble with environment variables (sbatch --export=ALL,SYSTEM=...,COUNT=...):
#SBATCH --job-name=ensemble
#SBATCH --cpus-per-task=4
#SBATCH --mem=2G
#SBATCH --time=02:00:00
#SBATCH --requeue
#SBATCH --output=ensemble-%A_%a.out
set -euo pipefail

SYSTEM=${SYSTEM:-delrin-steel}
COUNT=${COUNT:-1000}
SEED=${SEED:-0}
DISTRIBUTION=${DISTRIBUTION:-normal}
TOLERANCE_SCALE=${TOLERANCE_SCALE:-1}
OUT=${OUT:-results/ensemble-shards}
BIN=${BIN:-granular-crystal}

: "${SLURM_ARRAY_TASK_ID:?submit as an array job: sbatch --array=1-N ...}"
: "${SLURM_ARRAY_TASK_COUNT:?submit as an array job: sbatch --array=1-N ...}"
export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}

# The shard number is the task id (the array must be 1..N, N = the task count).
"$BIN" --quiet ensemble \
  --system "$SYSTEM" --mode mr-si --count "$COUNT" --seed "$SEED" \
  --distribution "$DISTRIBUTION" --tolerance-scale "$TOLERANCE_SCALE" \
  --shard "${SLURM_ARRAY_TASK_ID}/${SLURM_ARRAY_TASK_COUNT}" \
  --out "$OUT/shard-${SLURM_ARRAY_TASK_ID}"
