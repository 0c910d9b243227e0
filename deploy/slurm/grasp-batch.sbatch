#!/usr/bin/env bash
# A dataset on Slurm: a job array, one task per shard, task ids 0 .. SHARDS-1. `grasp
# batch` takes its shard from SLURM_ARRAY_TASK_ID of FLOATGRASP_SHARD_COUNT (= SHARDS), so
# a task resubmitted alone (`sbatch --array=7 ...`) is still shard 7 of SHARDS. Every task
# appends to its own result log in $OUT, so a requeued or rerun task resumes where it
# stopped.
#
#   MANIFEST=$PWD/objects.jsonl OUT=$PWD/out SHARDS=32 sbatch --array=0-31 deploy/slurm/grasp-batch.sbatch
#   # then, once all tasks ended (or chain it: --dependency=afterany:JOBID):
#   grasp batch merge --out "$OUT" --manifest "$MANIFEST"
#
#SBATCH --job-name=grasp-batch
#SBATCH --cpus-per-task=2
#SBATCH --mem=2G
#SBATCH --time=04:00:00
#SBATCH --requeue
#SBATCH --output=grasp-batch-%A_%a.log
set -euo pipefail
: "${MANIFEST:?set MANIFEST to the dataset manifest (JSON Lines)}"
: "${OUT:?set OUT to the output folder (on a shared file system)}"
export FLOATGRASP_SHARD_COUNT="${SHARDS:?set SHARDS to the number of shards (the array is 0-(SHARDS-1))}"

# The binary: a `grasp` on PATH (cargo install --path crates/grasp-cli, or a site module,
# e.g. `module load floatgrasp`), or the container image through Apptainer:
#   GRASP="apptainer exec --bind $OUT,$(dirname "$MANIFEST") grasp.sif grasp"
GRASP=${GRASP:-grasp}

$GRASP batch --manifest "$MANIFEST" --out "$OUT"
