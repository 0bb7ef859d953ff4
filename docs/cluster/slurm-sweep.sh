#!/bin/bash
# A speed × damping sweep as a Slurm array job: task K of N runs shard K/N of the grid, and a
# second job, started once every task has finished, merges the shards into the sweep's tables
# and figure (the same bytes an unsharded `hddas sweep` writes).
#
#   sbatch docs/cluster/slurm-sweep.sh                      # the array: 8 shards
#   sbatch --dependency=afterok:<array job id> --wrap \
#     'hddas merge shards/sweep-*-of-8.json --csv sweep.csv --json-out sweep.json --svg sweep.svg'
#
# `hddas` must be on the PATH of the compute nodes (e.g. `cargo install --path server` on a
# shared file system), and the working directory shared between them.
#SBATCH --job-name=hddas-sweep
#SBATCH --array=1-8
#SBATCH --cpus-per-task=4
#SBATCH --time=00:30:00
#SBATCH --output=shards/slurm-%A_%a.out

set -euo pipefail
mkdir -p shards
N=${SLURM_ARRAY_TASK_COUNT}
K=${SLURM_ARRAY_TASK_ID}
# Every task must run the same grid and spec: merge refuses shards whose parameters differ.
hddas sweep \
  --speeds-rpm 100,150,200,250,300,350,400,450,500,550,600,650,700 \
  --dampings-ns-per-m 1200,1600,2000,2300,2600,3000,3600 \
  --road-class B \
  --shard "${K}/${N}" --shard-out "shards/sweep-${K}-of-${N}.json"
