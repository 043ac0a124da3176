#!/usr/bin/env bash
# HTTP throughput of `bikestab serve` with wrk (docs/BENCHMARKS.md, "HTTP API"): starts the
# Release server on a free loopback port with a fresh database, runs each scenario of
# bench/http/api.lua (2 wrk threads, keep-alive), prints the rates and the ratios to health.
#   scripts/bench_http.sh            DURATION=10s CONNECTIONS=8 SERVER_THREADS=16 BUILD_DIR=build/release
set -euo pipefail
cd "$(dirname "$0")/.."
build="${BUILD_DIR:-build/release}"
duration="${DURATION:-10s}"
connections="${CONNECTIONS:-8}"
server_threads="${SERVER_THREADS:-16}"
command -v wrk >/dev/null || { echo "bench_http: wrk is missing (scripts/deps.sh --bench)" >&2; exit 2; }
[[ -x "$build/bin/bikestab" ]] || scripts/build.sh release

tmp=$(mktemp -d)
pid=""
cleanup() {
  if [[ -n "$pid" ]] && kill -0 "$pid" 2>/dev/null; then kill -TERM "$pid"; wait "$pid" || true; fi
  rm -rf "$tmp"
}
trap cleanup EXIT

"$build/bin/bikestab" serve --host 127.0.0.1 --port 0 --db "$tmp/bench.db" --threads "$server_threads" 2>"$tmp/serve.log" &
pid=$!
port=""
for _ in $(seq 100); do
  port=$(grep -o '"url":"http://127.0.0.1:[0-9]*"' "$tmp/serve.log" 2>/dev/null | grep -o '[0-9]*"$' | tr -d '"' || true)
  [[ -n "$port" ]] && break
  sleep 0.1
done
[[ -n "$port" ]] || { echo "bench_http: the server did not start:" >&2; cat "$tmp/serve.log" >&2; exit 1; }
url="http://127.0.0.1:$port"
curl -sf -X POST -H 'Content-Type: application/json' -d '{"bicycle": {"preset": "benchmark"}}' "$url/api/v1/band" >/dev/null

echo "bench_http: $(date -u +%Y-%m-%dT%H:%MZ), $(nproc) cores, load $(cut -d" " -f1-3 /proc/loadavg), wrk -t2 -c$connections -d$duration, server --threads $server_threads, $url"
declare -A rps
for scenario in health eigenvalues band-miss band-hit; do
  : >"$tmp/serve.log"  # the request log of one scenario at a time
  line=$(wrk -t2 -c"$connections" -d"$duration" --latency -s bench/http/api.lua "$url" -- "$scenario" | grep '^RESULT')
  rps[$scenario]=$(sed -E 's/.* rps=([0-9.]+).*/\1/' <<<"$line")
  printf '%-12s %s\n' "$scenario" "${line#RESULT }"
done
for scenario in eigenvalues band-miss band-hit; do
  awk -v s="$scenario" -v a="${rps[$scenario]}" -v b="${rps[health]}" \
    'BEGIN { r = a / b; printf "ratio %-12s / health = %.2f %s\n", s, r, (r >= 0.70 ? "(>= 0.70: ok)" : "(< 0.70: BELOW TARGET)") }'
done
