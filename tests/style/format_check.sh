#!/usr/bin/env bash
# Fails when a C++ file of the tree drifts from .clang-format; prints the files to reformat and the command.
set -euo pipefail
cd "$(dirname "$0")/../.."
format=${CLANG_FORMAT:-clang-format}
mapfile -t files < <(git ls-files '*.cpp' '*.h' 2>/dev/null || find . -name '*.cpp' -o -name '*.h' | grep -v '^./build')
drift=()
for f in "${files[@]}"; do
  if ! "$format" --dry-run --Werror "$f" >/dev/null 2>&1; then drift+=("$f"); fi
done
if [ ${#drift[@]} -gt 0 ]; then
  printf 'not formatted by .clang-format: %s\n' "${drift[@]}"
  echo "fix: $format -i ${drift[*]}"
  exit 1
fi
echo "format: ${#files[@]} files match .clang-format"
