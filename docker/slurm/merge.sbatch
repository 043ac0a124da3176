#!/usr/bin/env bash
# The merge of a sharded bikestab sweep, submitted with --dependency=afterok:<array job> so that
# it runs once every shard has succeeded (docker/slurm/submit.sh):
#   sbatch --dependency=afterok:123 --export=ALL,SHARDS=4,WORK=/shared/dir,OUT=/shared/bikestab.db merge.sbatch
# OUT may be a server's database: the merged study is then listed and served like any other.
# The merge refuses, by file name, a missing, duplicated, incomplete or foreign shard.
#SBATCH --job-name=bikestab-merge
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
set -euo pipefail
: "${SHARDS:?SHARDS: the number of shards N}" "${WORK:?WORK: the shared directory of the shard files}" "${OUT:?OUT: the database that receives the study}"
files=()
for ((k = 0; k < SHARDS; k++)); do files+=("$WORK/shard-$k.db"); done
exec "${BIKESTAB:-bikestab}" study merge "$OUT" "${files[@]}"
