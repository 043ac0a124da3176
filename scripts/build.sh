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
  # gcc. With clang (CXX=clang++ scripts/build.sh sanitize) the build carries libFuzzer's
  # coverage and the fuzz targets (CMakeLists.txt), but its tests run 2.5 to 4 times slower.
  sanitize) args=(-DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1" -DBIKESTAB_SANITIZE=ON -DBIKESTAB_BUILD_BENCHMARKS=OFF) ;;
  *) echo "usage: scripts/build.sh release|sanitize" >&2; exit 2 ;;
esac
cmake -S . -B "build/$flavour" -G Ninja -DBIKESTAB_WERROR=ON "${args[@]}" "$@" >/dev/null
cmake --build "build/$flavour" -j "$jobs"
