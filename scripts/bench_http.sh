#!/usr/bin/env bash
# HTTP throughput of `bikestab serve` with wrk (docs/BENCHMARKS.md, "HTTP API"): starts the
# Release server on a free loopback port with a fresh database, runs each scenario of
# bench/http/api.lua (2 wrk threads, keep-alive), prints the rates and the ratios to health.
# With ROUNDS > 1 the four scenarios run that many times in turn (a shared machine drifts) and
# the ratios are of the median rates.
#   scripts/bench_http.sh            DURATION=10s ROUNDS=1 CONNECTIONS=8 SERVER_THREADS=16 BUILD_DIR=build/release
set -euo pipefail
cd "$(dirname "$0")/.."
build="${BUILD_DIR:-build/release}"
duration="${DURATION:-10s}"
rounds="${ROUNDS:-1}"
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
declare -A rates
server_cpu_ticks() { awk '{ print $14 + $15 }' "/proc/$pid/stat"; }
for round in $(seq "$rounds"); do
  for scenario in health eigenvalues eigenvalues-random band-miss band-hit; do
    : >"$tmp/serve.log"  # the request log of one scenario at a time
    cpu0=$(server_cpu_ticks)
    line=$(wrk -t2 -c"$connections" -d"$duration" --latency -s bench/http/api.lua "$url" -- "$scenario" | grep '^RESULT')
    cpu1=$(server_cpu_ticks)
    rates[$scenario]+="$(sed -E 's/.* rps=([0-9.]+).*/\1/' <<<"$line") "
    requests=$(sed -E 's/.*requests=([0-9]+).*/\1/' <<<"$line")
    # The server's CPU (user + system, all its threads) per request, in microseconds.
    cpu_us=$(awk -v t="$((cpu1 - cpu0))" -v hz="$(getconf CLK_TCK)" -v n="$requests" 'BEGIN { printf "%.1f", t / hz * 1e6 / n }')
    printf '%-18s round %d  %s server_cpu_us=%s\n' "$scenario" "$round" "${line#RESULT }" "$cpu_us"
  done
done
median() { tr ' ' '\n' <<<"$1" | grep . | sort -g | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }
health=$(median "${rates[health]}")
printf 'median rps: health %.0f' "$health"
for scenario in eigenvalues eigenvalues-random band-miss band-hit; do printf ', %s %.0f' "$scenario" "$(median "${rates[$scenario]}")"; done
echo
for scenario in eigenvalues eigenvalues-random band-miss band-hit; do
  awk -v s="$scenario" -v a="$(median "${rates[$scenario]}")" -v b="$health" \
    'BEGIN { r = a / b; printf "ratio %-12s / health = %.2f %s\n", s, r, (r >= 0.70 ? "(>= 0.70: ok)" : "(< 0.70: BELOW TARGET)") }'
done
