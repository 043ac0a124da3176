#!/usr/bin/env bash
# One shard of a sharded bikestab sweep per array task (docs/STUDIES.md, "Sharding"):
#   sbatch --array=0-3 --export=ALL,SPEC=spec.json,SHARDS=4,WORK=/shared/dir docker/slurm/shards.sbatch
# (docker/slurm/submit.sh does that and submits the merge after it). Each task writes its own
# file WORK/shard-K.db, K = SLURM_ARRAY_TASK_ID; a task that is requeued or resubmitted after a
# failure resumes from its file. WORK must be visible to every node (a shared file system).
#SBATCH --job-name=bikestab-shards
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --requeue
set -euo pipefail
: "${SPEC:?SPEC: the study spec (JSON file)}" "${SHARDS:?SHARDS: the number of shards N}" "${WORK:?WORK: the shared directory of the shard files}"
exec "${BIKESTAB:-bikestab}" study run "$SPEC" --shards "$SHARDS" --db "$WORK/shard-$SLURM_ARRAY_TASK_ID.db"
