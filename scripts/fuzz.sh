#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz/, clang with address + undefined sanitizers) into
# build/fuzz and runs each on its seed corpus, tests/fuzz/corpus/<name>/, for a bounded time:
#   scripts/fuzz.sh [SECONDS_PER_TARGET (20)] [TARGET...]   e.g. scripts/fuzz.sh 600 design_fuzzer
# Prints each target's libFuzzer summary (executions, inputs added, findings). A crash, an
# unexpected exception (fuzz/fuzz_support.h), a sanitizer report, a leak, a timeout or running
# out of memory fails the run; the input is saved in build/fuzz/findings/<target>/ (docs/FUZZING.md
# says how to turn it into a regression test). New inputs go to build/fuzz/corpus/<target>/,
# never into the committed seeds. BIKESTAB_FUZZ_BUILD names a build directory that has the
# targets already (the clang sanitizer build, build/sanitize, as scripts/test.sh does): then
# nothing is configured and the targets are only brought up to date there.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-20}"
shift || true
targets=("$@")
((${#targets[@]})) || targets=(design_fuzzer study_spec_fuzzer request_fuzzer)

build="${BIKESTAB_FUZZ_BUILD:-build/fuzz}"
if [[ $build == build/fuzz ]]; then
  CC=clang CXX=clang++ cmake -S . -B build/fuzz -G Ninja -DCMAKE_BUILD_TYPE=Fuzz -DBIKESTAB_FUZZ=ON >/dev/null
fi
cmake --build "$build" -j "${BIKESTAB_JOBS:-$(nproc)}" --target "${targets[@]}"

status=0
for t in "${targets[@]}"; do
  seeds="tests/fuzz/corpus/${t%_fuzzer}"
  work="build/fuzz/corpus/$t"
  findings="build/fuzz/findings/$t"
  log="build/fuzz/$t.log"
  mkdir -p "$work" "$findings"
  echo "== fuzz: $t for ${seconds} s from $seeds ($(ls "$seeds" | wc -l) seeds)"
  if "$build/bin/$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=16384 \
      -print_final_stats=1 -artifact_prefix="$findings/" "$work" "$seeds" >"$log" 2>&1; then
    result="no findings"
  else
    result="FINDING (exit $?): see below and $findings/"
    status=1
  fi
  grep -E '^(#[0-9]+[[:space:]]+(INITED|DONE)|Done [0-9]+ runs|stat::(number_of_executed_units|average_exec_per_sec|new_units_added|peak_rss_mb))' "$log" || true
  echo "   $t: $result"
  if ((status)) && grep -q -E 'FINDING|ERROR: (libFuzzer|AddressSanitizer|LeakSanitizer)|runtime error|deadly signal' "$log"; then
    grep -E -A30 'FINDING|ERROR: (libFuzzer|AddressSanitizer|LeakSanitizer)|runtime error' "$log" | head -60
  fi
done
exit $status
