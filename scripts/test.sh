#!/usr/bin/env bash
# Installs what is missing, builds Release and the sanitizer build (address + undefined),
# lints with clang-tidy after the Release build (scripts/lint.sh), runs every test with ctest
# in both, then runs each libFuzzer target for BIKESTAB_FUZZ_SECONDS (20) on its seed corpus
# (scripts/fuzz.sh, docs/FUZZING.md; from a clang sanitizer build when it has them), and
# exits non-zero on any failure (a lint failure or a fuzzer's finding too; the tests run regardless).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/deps.sh
status=0
for flavour in release sanitize; do
  echo "== $flavour: build"
  scripts/build.sh "$flavour"
  if [[ $flavour == release ]]; then
    echo "== release: lint"
    if ! scripts/lint.sh build/release; then
      status=1
    fi
  fi
  echo "== $flavour: test"
  export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1" UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
  if ! ctest --test-dir "build/$flavour" --output-on-failure -j "${BIKESTAB_JOBS:-$(nproc)}"; then
    status=1
  fi
done
echo "== fuzz: build and run each target for ${BIKESTAB_FUZZ_SECONDS:-20} s"
# The clang sanitizer build has the fuzz targets (CMakeLists.txt); with gcc, fuzz.sh builds its own.
fuzz_build=build/fuzz
if [[ -x build/sanitize/bin/design_fuzzer ]]; then fuzz_build=build/sanitize; fi
if ! BIKESTAB_FUZZ_BUILD=$fuzz_build scripts/fuzz.sh "${BIKESTAB_FUZZ_SECONDS:-20}"; then
  status=1
fi
exit $status
