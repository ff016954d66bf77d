#!/bin/sh
# The product needs neither NLopt nor Google Benchmark: no product source includes them, and the
# project configures with both hidden from CMake (the benchmarks that need them are then left out).
set -e
root="$1"
scratch="$2"
found=$(grep -rlE '#[[:space:]]*include[[:space:]]*[<"](nlopt|benchmark/)' "$root/src" "$root/server" "$root/builder" || true)
if [ -n "$found" ]; then
  echo "product sources include a benchmark-only library:"
  echo "$found"
  exit 1
fi
rm -rf "$scratch"
cmake -S "$root" -B "$scratch" -DCMAKE_DISABLE_FIND_PACKAGE_NLopt=ON -DCMAKE_DISABLE_FIND_PACKAGE_benchmark=ON \
  -DBUILD_TESTING=OFF >"$scratch.log" 2>&1 || { cat "$scratch.log"; exit 1; }
for target in roadmap-server roadmap-build roadmap-query roadmap-bench; do
  grep -q "^$target:" "$scratch/Makefile" || { echo "no target $target"; exit 1; }
done
if grep -q "^roadmap-json-bench:" "$scratch/Makefile"; then echo "roadmap-json-bench configured without Google Benchmark"; exit 1; fi
rm -rf "$scratch" "$scratch.log"
echo "configures without NLopt and Google Benchmark"
