#!/usr/bin/env bash
# Configures and builds one flavour into build/<flavour>:
#   scripts/build.sh release|sanitize [extra CMake arguments...]
set -euo pipefail
cd "$(dirname "$0")/.."
flavour="${1:-release}"
shift || true
jobs="${BIKESTAB_JOBS:-$(nproc)}"
case "$flavour" in
  release)  args=(-DCMAKE_BUILD_TYPE=Release) ;;
  # clang (when installed, as scripts/deps.sh does): it compiles the sanitizer build in about
  # two thirds of gcc's time, the fuzz targets come with it, and a second compiler sees the code.
  sanitize) args=(-DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1" -DBIKESTAB_SANITIZE=ON -DBIKESTAB_BUILD_BENCHMARKS=OFF)
            if command -v clang++ >/dev/null; then args+=(-DCMAKE_CXX_COMPILER=clang++); fi ;;
  *) echo "usage: scripts/build.sh release|sanitize" >&2; exit 2 ;;
esac
cmake -S . -B "build/$flavour" -G Ninja -DBIKESTAB_WERROR=ON "${args[@]}" "$@" >/dev/null
cmake --build "build/$flavour" -j "$jobs"
