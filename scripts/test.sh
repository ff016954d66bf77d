#!/usr/bin/env bash
# From a fresh machine: install dependencies, build, run every test, then fuzz every input parser
# (scripts/fuzz.sh; FUZZ_SECONDS per target, default 30).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build.sh
cd build
ctest --output-on-failure -j"$(nproc)" --timeout 900
cd ..
fuzz_start=$(date +%s)
status=0
scripts/fuzz.sh "${FUZZ_SECONDS:-30}" || status=$?
echo "fuzz stage: $(($(date +%s) - fuzz_start)) s"
exit "$status"
