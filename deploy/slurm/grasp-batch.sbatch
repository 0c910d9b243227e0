#!/usr/bin/env bash
# A dataset on Slurm: a job array, one task per shard. Slurm sets SLURM_ARRAY_TASK_ID,
# SLURM_ARRAY_TASK_MIN and SLURM_ARRAY_TASK_COUNT, from which `grasp batch` takes its shard
# (task ids may start at any value). Every task appends to its own result log in $OUT, so a
# requeued or rerun task resumes where it stopped.
#
#   MANIFEST=$PWD/objects.jsonl OUT=$PWD/out sbatch --array=0-31 deploy/slurm/grasp-batch.sbatch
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

# The binary: a `grasp` on PATH (cargo install --path crates/grasp-cli, or a site module,
# e.g. `module load floatgrasp`), or the container image through Apptainer:
#   GRASP="apptainer exec --bind $OUT,$(dirname "$MANIFEST") grasp.sif grasp"
GRASP=${GRASP:-grasp}

$GRASP batch --manifest "$MANIFEST" --out "$OUT"
