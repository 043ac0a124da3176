#!/usr/bin/env bash
# Installs what is missing, builds Release and the sanitizer build (address + undefined),
# runs every test with ctest in both, and exits non-zero on any failure.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/deps.sh
status=0
for flavour in release sanitize; do
  echo "== $flavour: build"
  scripts/build.sh "$flavour"
  echo "== $flavour: test"
  export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1" UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
  if ! ctest --test-dir "build/$flavour" --output-on-failure -j "${BIKESTAB_JOBS:-$(nproc)}"; then
    status=1
  fi
done
exit $status
