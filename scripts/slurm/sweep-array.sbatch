#!/usr/bin/env bash
# One shard of `phantasis sweep` per array task: task id K of N shards runs `sweep --shard K/N`
# into $PHANTASIS_OUT/shard-K, with --resume, so a task that was killed, requeued or
# resubmitted goes on from its journal. Submit with scripts/slurm/submit.sh, or by hand:
#
#   sbatch --array=1-N --export=ALL,PHANTASIS_BIN=/abs/phantasis,PHANTASIS_OUT=/abs/dir \
#       scripts/slurm/sweep-array.sbatch SCENARIO --grid PATH=V1,V2,... --runs R [--seed S]
#
# N is $PHANTASIS_SHARDS when set (needed to re-run one task alone: `--array=3` has a task
# count of 1), else $SLURM_ARRAY_TASK_COUNT. Do not pass --threads, --shard, --out or
# --resume: the worker count is $SLURM_CPUS_PER_TASK (sbatch --cpus-per-task, default 1).
#SBATCH --job-name=phantasis-sweep
#SBATCH --cpus-per-task=1
set -euo pipefail
: "${PHANTASIS_BIN:?set PHANTASIS_BIN to the phantasis binary (e.g. target/release/phantasis)}"
: "${PHANTASIS_OUT:?set PHANTASIS_OUT to the results directory}"
: "${SLURM_ARRAY_TASK_ID:?not an array task (submit with --array=1-N)}"
K=$SLURM_ARRAY_TASK_ID
N=${PHANTASIS_SHARDS:-${SLURM_ARRAY_TASK_COUNT:?}}
exec "$PHANTASIS_BIN" sweep "$@" --shard "$K/$N" --threads "${SLURM_CPUS_PER_TASK:-1}" \
    --out "$PHANTASIS_OUT/shard-$K" --resume
