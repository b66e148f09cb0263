#!/usr/bin/env bash
# A study split over a Slurm array: one task per shard, then one merge after all of them.
#   sbatch --parsable docs/examples/slurm-array.sh          # prints the array's job id
#   sbatch --dependency=afterok:<job id> --wrap \
#     "shading-study merge $PWD/shards/* --out $PWD/reports/latest"
# A task that failed, was cancelled or ran past its time limit leaves the others' shards
# whole, and the merge job never starts (afterok); run that task alone again, then merge:
#   sbatch --array=3 docs/examples/slurm-array.sh
# Checked on a real one-node Slurm 22.05 by bench/slurm.sh (CI runs it on the quick suite
# and the library of assets/library).
#
# Lines to change for your cluster: the partition (add `#SBATCH --partition=NAME`), the
# time limit, the array (1-N, and --shard-count N below to match), STUDY_SUITE (a built-in
# suite or a suite file, such as a library of your assets) and SHARDS, which must be on
# storage the merge job can read (the folder you submit from, by default); pass the two
# with `sbatch --export=ALL,STUDY_SUITE=...,SHARDS=...`.
#SBATCH --job-name=shading-study
#SBATCH --array=1-4
#SBATCH --time=00:30:00
#SBATCH --cpus-per-task=1
# A GPU: on a cluster whose slurm.conf declares GPUs as a generic resource (GresTypes=gpu),
# ask for one per task by deleting one '#' from the next line. Without one (a CPU
# partition, or a cluster with no GRES; there sbatch refuses the line with "Invalid generic
# resource (gres) specification") the study renders on Mesa's software drivers (lavapipe):
# its error metrics are that renderer's, which a GPU's match up to rounding, but its GPU
# times are the CPU's time to rasterise, which rank configurations for that renderer only
# and say nothing about a GPU's. The merge ranks by evaluations unless it measures again
# (merge --measure).
##SBATCH --gpus=1
set -euo pipefail
# --shard auto reads SLURM_ARRAY_TASK_ID: with --shard-count 4, task K runs shard K/4, so
# a task submitted alone again (--array=K) runs the same shard. Every task writes its own
# folder, and its shard.json last: a task cut off leaves a folder the merge refuses.
shading-study run --suite "${STUDY_SUITE:-default}" --shard auto --shard-count 4 --quiet \
    --out "${SHARDS:-shards}/$SLURM_ARRAY_TASK_ID"
