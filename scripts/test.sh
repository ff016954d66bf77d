#!/usr/bin/env bash
# From a fresh machine: install dependencies, build, check the style, and run every test in stages; each stage
# prints its duration and the first failing stage ends the run. docs/development.md describes each stage.
#   scripts/test.sh           every stage (what CI runs)
#   scripts/test.sh --fast    install, build, style (format, docs names), unit
#   scripts/test.sh --full    the stages after unit, on an existing build/
# FUZZ_SECONDS: seconds per fuzz target (default 15 here; scripts/fuzz.sh alone defaults to 30).
set -euo pipefail
cd "$(dirname "$0")/.."
mode=${1:-all}
case $mode in
  all | --fast | --full) ;;
  *)
    echo "usage: scripts/test.sh [--fast | --full]" >&2
    exit 2
    ;;
esac
stage() {  # NAME COMMAND...
  local name=$1 start status=0
  shift
  start=$(date +%s)
  echo "== stage $name"
  "$@" || status=$?
  echo "== stage $name: $(($(date +%s) - start)) s (exit $status)"
  return "$status"
}
ctest_in_build() {  # CTEST-ARGS...
  (cd build && ctest --output-on-failure -j"$(nproc)" --timeout 900 "$@")
}
# Tests outside these groups are unit tests, so a test of a new group is never skipped.
groups='^(integration|browser|container|deploy|layering|style)\.'
if [ "$mode" != --full ]; then
  stage install scripts/install-deps.sh
  stage build scripts/build.sh
  stage style ctest_in_build -R '^style\.'
  stage unit ctest_in_build -E "$groups"
fi
if [ "$mode" != --fast ]; then
  stage layering ctest_in_build -R '^layering\.'
  stage integration ctest_in_build -R '^integration\.'
  stage browser ctest_in_build -R '^browser\.'
  stage container ctest_in_build -R '^(container|deploy)\.'
  stage sanitizers scripts/sanitize.sh
  stage tidy scripts/tidy.sh
  stage fuzz scripts/fuzz.sh "${FUZZ_SECONDS:-15}"
fi
