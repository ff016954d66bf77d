#!/usr/bin/env bash
# From a fresh machine: install dependencies, build, run every test, then fuzz every input parser
# (scripts/fuzz.sh; FUZZ_SECONDS per target, default 30). Each stage prints its duration.
set -euo pipefail
cd "$(dirname "$0")/.."
stage() {  # NAME COMMAND...
  local name=$1 start status=0
  shift
  start=$(date +%s)
  echo "== stage $name"
  "$@" || status=$?
  echo "== stage $name: $(($(date +%s) - start)) s (exit $status)"
  return "$status"
}
stage install scripts/install-deps.sh
stage build scripts/build.sh
stage tests bash -c 'cd build && ctest --output-on-failure -j"$(nproc)" --timeout 900'
stage fuzz scripts/fuzz.sh "${FUZZ_SECONDS:-30}"
