#!/usr/bin/env bash
# Installs the Debian packages bikestab needs, and only those that are missing.
# The single list of the project's dependencies. Idempotent and non-interactive.
#   scripts/deps.sh            build + test dependencies
#   scripts/deps.sh --bench    also the benchmark tools (wrk, hyperfine)
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git ca-certificates
  libeigen3-dev          # Eigen 3.4, incl. unsupported/Eigen/AutoDiff
  libnlopt-cxx-dev       # NLopt C++ API
  nlohmann-json3-dev     # JSON
  libsqlite3-dev         # SQLite 3
  libcpp-httplib-dev     # HTTP server (shared library, see docs/ARCHITECTURE.md)
  libcli11-dev           # command-line parsing (CLI11, header-only)
  libgtest-dev           # GoogleTest
  libbenchmark-dev       # Google Benchmark
  clang-tidy             # scripts/lint.sh (.clang-tidy), run by scripts/test.sh
  clang libclang-rt-14-dev  # libFuzzer targets (fuzz/), run by scripts/test.sh
  nginx                  # the reverse proxy of docker/compose.yaml, tested in front of bikestab
  python3-yaml           # tests/proxy/compose_test.py parses docker/compose.yaml
  slurm-wlm munge        # a one-node Slurm cluster for the sharded-study test (docker/slurm/)
  # the Python module (python/) and its tests; Debian's python3, not another on PATH
  python3-dev pybind11-dev python3-pybind11 python3-numpy python3-pytest python3-matplotlib
  python3-uncertainties  # ufloats (BicycleParameters' values) in the Python module's tests
)
# The web page (web/) and its browser tests (tests/web/): headless chromium, and node + npm
# for `npm ci` unless a node is already on PATH (Debian 12's nodejs is 18, which is enough).
packages+=(chromium)
if ! command -v node >/dev/null 2>&1; then
  packages+=(nodejs npm)
fi
if [[ "${1:-}" == "--bench" ]]; then
  packages+=(wrk hyperfine)
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if ((${#missing[@]} == 0)); then
  echo "deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "deps: installing ${missing[*]}"
sudo=""
if [[ $(id -u) -ne 0 ]]; then sudo="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "deps: done"
