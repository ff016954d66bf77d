#!/usr/bin/env bash
# From a fresh machine: install dependencies, build, build the default roadmap into
# ./data if the store has none, then serve it on 127.0.0.1:8080 (Ctrl-C drains and stops).
set -euo pipefail
cd "$(dirname "$0")/.."
DATA="${DATA:-$PWD/data}"
scripts/install-deps.sh
scripts/build.sh
build/builder/roadmap-build --out "$DATA" --if-missing
exec build/server/roadmap-server --data "$DATA" --host 127.0.0.1 --port "${PORT:-8080}" "$@"
