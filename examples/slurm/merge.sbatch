#!/bin/bash
# Merges the shards of a wsan sweep once the array job that ran them has succeeded:
#
#   array=$(sbatch --parsable --array=1-8 examples/slurm/sweep.sbatch SWEEP.toml OUT 8)
#   sbatch --dependency=afterok:$array examples/slurm/merge.sbatch OUT 8
#
# writes OUT/all (runs.csv, summary.json, summary.csv, ...), byte for byte what one
# `wsan batch` of the whole sweep writes. The shard folders carry everything merge needs
# (the sweep and its scenario are in each shard's sweep.json). The wsan binary is $WSAN
# (default: wsan on the PATH).
#SBATCH --job-name=wsan-merge
#SBATCH --cpus-per-task=1
#SBATCH --output=wsan-merge-%j.out
set -euo pipefail

if [ $# -ne 2 ]; then
  echo "usage: sbatch --dependency=afterok:ARRAY_JOB $0 OUT N" >&2
  exit 2
fi
out=$1 shards=$2
folders=()
for i in $(seq 1 "$shards"); do
  folders+=("$out/shard-$i")
done
exec "${WSAN:-wsan}" merge --out "$out/all" "${folders[@]}"
