#!/usr/bin/env bash
# From a fresh machine: install dependencies, build, build the default roadmap
# into ./data if the store has none.
set -euo pipefail
cd "$(dirname "$0")/.."
DATA="${DATA:-$PWD/data}"
scripts/install-deps.sh
scripts/build.sh
build/builder/roadmap-build --out "$DATA" --if-missing
