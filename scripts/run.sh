#!/usr/bin/env bash
# Installs what is missing, builds Release and starts the service on http://127.0.0.1:8080
# with its SQLite database in ./var/bikestab.db (created on first start).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/deps.sh
scripts/build.sh release
mkdir -p var
exec build/release/bin/bikestab serve --host 127.0.0.1 --port 8080 --db var/bikestab.db "$@"
