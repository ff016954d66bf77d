#!/usr/bin/env bash
# From a fresh machine: install dependencies, build, build the default roadmap into ./data if the store
# has none, then run the default deployment (scripts/serve.sh: nginx on 127.0.0.1:8080 in front of
# roadmap-server) in the foreground; Ctrl-C or SIGTERM drains and stops both.
set -euo pipefail
cd "$(dirname "$0")/.."
export DATA="${DATA:-$PWD/data}" BUILD="${BUILD:-$PWD/build}"
scripts/install-deps.sh
scripts/build.sh
"$BUILD/builder/roadmap-build" --out "$DATA" --if-missing
exec scripts/serve.sh "$@"
