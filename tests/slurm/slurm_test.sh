#!/usr/bin/env bash
# The sharded study on a real Slurm (docs/STUDIES.md, "Sharding"): a one-node cluster started
# by tests/slurm/cluster.sh (munged, slurmctld, slurmd of Debian's slurm-wlm), the shipped
# docker/slurm/submit.sh submitting the sbatch array of 4 shards and the merge that depends on it
# (afterok); the merged study's result must equal an unsharded run's, byte for byte, for a grid,
# a sample and a multi-start. Every wait
# is bounded; the daemons are stopped on any exit (trap).
#   tests/slurm/slurm_test.sh path/to/bikestab
set -euo pipefail
bin=$(realpath "${1:?usage: slurm_test.sh path/to/bikestab}")
here=$(dirname "$(realpath "$0")")
root=$(realpath "$here/../..")
dir=$(mktemp -d /tmp/bikestab-slurm.XXXXXX)
cleanup() {
  "$here/cluster.sh" stop "$dir/cluster" || true
  rm -rf "$dir"
}
trap cleanup EXIT
fail() {
  echo "slurm_test: FAIL: $*" >&2
  for f in "$dir"/*-work/*.log "$dir"/cluster/slurmctld.log "$dir"/cluster/slurmd.log; do
    [[ -f $f ]] && { echo "---- $f (last 30 lines)" >&2; tail -n 30 "$f" >&2; }
  done
  exit 1
}

mkdir -p "$dir/cluster"
"$here/cluster.sh" start "$dir/cluster" || fail "the one-node cluster did not start (its logs are above)"
# shellcheck disable=SC1091
source "$dir/cluster/env"

# 3 axes, 20 x 20 x 10 = 4,000 grid points (the steer axis tilts beyond pi/2 unrealisable).
cat >"$dir/spec.json" <<'JSON'
{"kind": "sweep", "name": "slurm: trail, tilt and rear mass centre", "base": {"preset": "benchmark"},
 "sweep": {"axes": [{"parameter": "c", "from": -0.05, "to": 0.25, "steps": 20},
                    {"parameter": "lam", "from": 0.1, "to": 1.6, "steps": 20},
                    {"parameter": "xB", "from": 0.2, "to": 0.5, "steps": 10}]}}
JSON
# Runs SPEC unsharded into NAME-single.db, then on the cluster as N shards (the shipped submit.sh,
# shards.sbatch, merge.sbatch) into NAME-merged.db; the two results must be equal, byte for byte.
on_slurm() {
  local name=$1 spec=$2 n=$3 work="$dir/$1-work"
  "$bin" study run "$spec" --db "$dir/$name-single.db" --json >/dev/null 2>&1 || fail "$name: the single run failed"
  local array merge
  read -r array merge < <(BIKESTAB=$bin "$root/docker/slurm/submit.sh" "$spec" "$n" "$work" "$dir/$name-merged.db")
  echo "slurm_test: $name: array job $array, merge job $merge (afterok:$array)"
  local deadline=$((SECONDS + 180)) s
  while :; do
    s=$(state "$merge")
    case $s in
      *COMPLETED*) break ;;
      *FAILED* | *CANCELLED* | *TIMEOUT* | *NODE_FAIL* | *OUT_OF_MEMORY*) fail "$name: merge job $merge ended $s" ;;
    esac
    ((SECONDS < deadline)) || fail "$name: the merge job $merge did not complete within 180 s (state: $s)"
    sleep 0.5
  done
  local tasks
  tasks=$(state "$array")
  [[ $tasks == "JobState=COMPLETED " ]] || fail "$name: array job $array: $tasks"
  grep -q "merged $n shards into study 1" "$work/merge.log" || fail "$name: the merge job's log has no merge"
  /usr/bin/python3 - "$dir/$name-single.db" "$dir/$name-merged.db" "$name" <<'PY' || fail "$name: the merged result differs from the single run's"
import sqlite3, sys
# The stored result document (store/studies_store.h: without the run's cache statistics).
query = "SELECT r.document FROM studies s JOIN study_results r ON r.id = s.result_id"
single, merged = (sqlite3.connect(p).execute(query).fetchall() for p in sys.argv[1:3])
assert len(single) == 1 and len(merged) == 1, (len(single), len(merged))
a, b = single[0][0], merged[0][0]
print(f"slurm_test: {sys.argv[3]}: single run {len(a)} bytes, merged {len(b)} bytes, equal: {a == b}")
sys.exit(0 if a == b else 1)
PY
  "$bin" study status "$work"/shard-*.db
}
state() { scontrol show job "$1" 2>/dev/null | grep -o 'JobState=[A-Z_]*' | sort -u | tr '\n' ' '; }

on_slurm grid "$dir/spec.json" 4
# The other kinds that shard: a sample (1,500 designs, 3 shards of 3 blocks each) and a
# multi-start (12 NLopt runs in 3 shards).
cat >"$dir/sample.json" <<'JSON'
{"kind": "sample", "name": "slurm: a sample", "base": {"preset": "benchmark"},
 "sample": {"variables": {"c": {"min": 0.0, "max": 0.15}, "lam": {"min": 0.2, "max": 0.45}, "w": {"min": 0.9, "max": 1.2}},
            "sampling": "sobol", "designs": 1500, "seed": 8, "best": 5}}
JSON
on_slurm sample "$dir/sample.json" 3
cat >"$dir/multistart.json" <<'JSON'
{"kind": "multistart", "name": "slurm: a multi-start", "base": {"preset": "benchmark"},
 "multistart": {"variables": {"c": {"min": 0.0, "max": 0.15}, "lam": {"min": 0.2, "max": 0.45}},
                "algorithm": "LN_SBPLX", "max_evaluations": 60, "starts": 12, "sampling": "lhs", "seed": 2}}
JSON
on_slurm multistart "$dir/multistart.json" 3
echo "slurm_test: PASS"
