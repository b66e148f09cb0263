#!/usr/bin/env bash
# A study split over a Slurm array: one task per shard, then one merge after all of them.
#   sbatch --parsable docs/examples/slurm-array.sh          # prints the array's job id
#   sbatch --dependency=afterok:<job id> --wrap \
#     "shading-study merge $PWD/shards/* --out $PWD/reports/latest"
#SBATCH --job-name=shading-study
#SBATCH --array=1-4
#SBATCH --gpus=1
#SBATCH --time=00:30:00
set -euo pipefail
# --shard auto reads SLURM_ARRAY_TASK_ID, _MIN and _COUNT (and _STEP): task 3 of 1-4 runs
# shard 3/4. Every task writes its own folder on storage the merge can read.
shading-study run --suite default --shard auto --quiet --out "shards/$SLURM_ARRAY_TASK_ID"
