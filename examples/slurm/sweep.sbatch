#!/bin/bash
# One shard of a wsan sweep per array task.
#
#   sbatch --array=1-8 examples/slurm/sweep.sbatch SWEEP.toml OUT 8
#
# runs shard I of 8 in task I, into OUT/shard-I (--jobs from --cpus-per-task). A task that
# fails or is pre-empted is resubmitted by its index alone, and resumes its shard where it
# stopped:
#
#   sbatch --array=3 examples/slurm/sweep.sbatch SWEEP.toml OUT 8
#
# Then merge once every task is done: examples/slurm/merge.sbatch. The wsan binary is $WSAN
# (default: wsan on the PATH).
#SBATCH --job-name=wsan-sweep
#SBATCH --cpus-per-task=1
#SBATCH --output=wsan-sweep-%A_%a.out
#SBATCH --requeue
set -euo pipefail

if [ $# -ne 3 ]; then
  echo "usage: sbatch --array=1-N $0 SWEEP.toml OUT N (N shards, one per array task)" >&2
  exit 2
fi
sweep=$1 out=$2 shards=$3
if [ -z "${SLURM_ARRAY_TASK_ID:-}" ]; then
  echo "$0: not an array task (submit it with sbatch --array=1-$shards)" >&2
  exit 2
fi
mkdir -p "$out"
exec "${WSAN:-wsan}" batch "$sweep" \
  --out "$out/shard-$SLURM_ARRAY_TASK_ID" \
  --shard "$SLURM_ARRAY_TASK_ID/$shards" \
  --jobs "${SLURM_CPUS_PER_TASK:-1}"
