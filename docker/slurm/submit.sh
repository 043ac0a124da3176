#!/usr/bin/env bash
# Submits a sharded bikestab sweep to Slurm: an array of N shard tasks (shards.sbatch) and the
# merge (merge.sbatch) that waits for all of them with --dependency=afterok. Prints the two job
# ids, "ARRAY_ID MERGE_ID".
#   docker/slurm/submit.sh SPEC.json N WORK_DIR OUT.db [sbatch options...]
# Progress meanwhile: `bikestab study status WORK_DIR/shard-*.db`.
set -euo pipefail
if (($# < 4)); then
  echo "usage: $0 SPEC.json N WORK_DIR OUT.db [sbatch options...]" >&2
  exit 2
fi
spec=$(realpath "$1") shards=$2 work=$(realpath -m "$3") out=$(realpath -m "$4")
shift 4
here=$(dirname "$(realpath "$0")")
mkdir -p "$work"
env_list="ALL,SPEC=$spec,SHARDS=$shards,WORK=$work,OUT=$out"
array=$(sbatch --parsable --array="0-$((shards - 1))" --output="$work/shard-%a.log" \
  --export="$env_list" "$@" "$here/shards.sbatch")
array=${array%%;*}
merge=$(sbatch --parsable --dependency="afterok:$array" --kill-on-invalid-dep=yes --output="$work/merge.log" \
  --export="$env_list" "$@" "$here/merge.sbatch")
echo "$array ${merge%%;*}"
