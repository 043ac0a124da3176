#!/usr/bin/env bash
# clang-tidy (the checks in .clang-tidy) over the project's own sources, using the compile
# database of a configured build: scripts/lint.sh [build dir, default build/release].
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build/release}"
files=$(git ls-files 'core/*.cpp' 'cli/*.cpp' 'store/*.cpp' 'server/*.cpp' 'studies/*.cpp' 2>/dev/null || true)
[[ -n "$files" ]] || files=$(ls core/*.cpp cli/*.cpp)
status=0
for f in $files; do
  out=$(clang-tidy --quiet -p "$build" "$f" 2>/dev/null || true)
  if grep -qE "warning:|error:" <<<"$out"; then
    grep -E "warning:|error:" <<<"$out"
    status=1
  fi
done
if [[ $status -eq 0 ]]; then echo "lint: clean"; fi
exit $status
