#!/usr/bin/env bash
# Runs clang-tidy-14 with the committed .clang-tidy over the product's sources (src/, server/, builder/), two
# files at a time, with the compile commands of BUILD_DIR (default build/, configured by scripts/build.sh).
#   scripts/tidy.sh [FILE...]
# Fails on any finding and prints each.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${BUILD_DIR:-build}
tidy=${CLANG_TIDY:-clang-tidy-14}
jobs=${TIDY_JOBS:-2}
if [ ! -f "$build/compile_commands.json" ]; then
  echo "tidy: no $build/compile_commands.json: configure first (scripts/build.sh)" >&2
  exit 2
fi
files=("$@")
if [ ${#files[@]} -eq 0 ]; then
  mapfile -t files < <(git ls-files 'src/*.cpp' 'server/*.cpp' 'builder/*.cpp')
fi
log=$(mktemp)
trap 'rm -f "$log"' EXIT
# --quiet: only findings; a file that does not compile fails clang-tidy, and so the run.
rc=0
printf '%s\n' "${files[@]}" | xargs -P "$jobs" -n 1 "$tidy" -p "$build" --quiet >"$log" 2>/dev/null || rc=$?
if [ "$rc" -ne 0 ] || grep -qE '(warning|error): ' "$log"; then
  cat "$log"
  echo "tidy: $(grep -cE '(warning|error): ' "$log") findings in ${#files[@]} files (clang-tidy exit $rc)"
  exit 1
fi
echo "tidy: ${#files[@]} files, no finding"
