#!/usr/bin/env bash
# A one-node Slurm cluster on this machine for the tests: Debian's munged, slurmctld and slurmd
# with the configuration of docker/slurm/slurm.conf.in, everything (munge key, state, logs,
# sockets) in one directory. Runs as root (the daemons' user here and in CI); no systemd, no
# cgroups (proctrack/linuxproc, task/none).
#   tests/slurm/cluster.sh start DIR   start, then wait (at most 60 s) for the node to be idle;
#                                      prints the logs and fails when it is not
#   tests/slurm/cluster.sh stop DIR    kill the daemons and wait for them to go
# After start, DIR/env holds `export SLURM_CONF=...` for the client commands (sbatch, squeue).
set -euo pipefail
here=$(dirname "$(realpath "$0")")
root=$(realpath "$here/../..")
cmd=${1:?usage: cluster.sh start|stop DIR} dir=${2:?usage: cluster.sh start|stop DIR}

free_port() {
  /usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'
}

logs() {
  for f in "$dir"/munged.log "$dir"/slurmctld.log "$dir"/slurmd.log; do
    [[ -f $f ]] && { echo "---- $f (last 40 lines)"; tail -n 40 "$f"; }
  done
  return 0
}

stop() {
  # The cluster's jobs first (their steps are slurmd's), bounded; then slurmd, slurmctld and
  # munged, by the pid each wrote, each waited for (bounded) and killed if it lingers.
  if [[ -f $dir/slurm.conf && -f $dir/slurmctld.pid ]] && kill -0 "$(cat "$dir/slurmctld.pid")" 2>/dev/null; then
    SLURM_CONF=$dir/slurm.conf scancel --quiet --user="$(id -un)" 2>/dev/null || true
    for _ in $(seq 40); do
      [[ -z $(SLURM_CONF=$dir/slurm.conf squeue -h -o %i 2>/dev/null) ]] && break
      sleep 0.25
    done
  fi
  for name in slurmd slurmctld munged; do
    local pidfile="$dir/$name.pid"
    [[ $name == munged ]] && pidfile="$dir/munge/munged.pid"
    [[ -f $pidfile ]] || continue
    local pid
    pid=$(cat "$pidfile")
    kill -TERM "$pid" 2>/dev/null || continue
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$pid" 2>/dev/null || true
  done
}

case $cmd in
start)
  for tool in munged mungekey slurmctld slurmd sbatch squeue scontrol sinfo; do
    command -v "$tool" >/dev/null || { echo "cluster.sh: $tool not found (scripts/deps.sh installs slurm-wlm munge)" >&2; exit 1; }
  done
  mkdir -p "$dir"/munge "$dir"/ctld "$dir"/slurmd
  chmod 700 "$dir" "$dir"/munge
  mungekey --create --keyfile="$dir/munge/munge.key" --force
  chmod 600 "$dir/munge/munge.key"
  munged --socket="$dir/munge/munge.socket" --key-file="$dir/munge/munge.key" \
    --pid-file="$dir/munge/munged.pid" --log-file="$dir/munged.log" --seed-file="$dir/munge/munged.seed" --force
  host=$(hostname -s)
  sed -e "s|@HOST@|$host|g" -e "s|@USER@|$(id -un)|g" -e "s|@DIR@|$dir|g" -e "s|@CPUS@|$(nproc)|g" \
    -e "s|@CTLD_PORT@|$(free_port)|g" -e "s|@SLURMD_PORT@|$(free_port)|g" \
    "$root/docker/slurm/slurm.conf.in" >"$dir/slurm.conf"
  echo "export SLURM_CONF=$dir/slurm.conf" >"$dir/env"
  export SLURM_CONF="$dir/slurm.conf"
  slurmctld -f "$SLURM_CONF" -i || { logs; exit 1; }   # -i: ignore a state left by another run
  slurmd -f "$SLURM_CONF" || { logs; exit 1; }
  for _ in $(seq 120); do
    state=$(sinfo -h -N -o '%T' 2>/dev/null || true)
    if [[ $state == idle ]]; then
      echo "cluster.sh: node $host idle (SLURM_CONF=$SLURM_CONF)"
      exit 0
    fi
    sleep 0.5
  done
  echo "cluster.sh: the node did not become idle within 60 s (state: '${state:-none}'); the logs:" >&2
  logs >&2
  stop
  exit 1
  ;;
stop) stop ;;
*) echo "usage: cluster.sh start|stop DIR" >&2; exit 2 ;;
esac
