#!/usr/bin/env bash
# Builds the libFuzzer targets of tests/fuzz/ (clang-14, ASan + UBSan) into build-fuzz/ and runs each for
# SECONDS (default 30) on a copy of its seed corpus (the tree's corpus never grows).
#   scripts/fuzz.sh [SECONDS] [TARGET...]
# Exits non-zero on a finding and prints the path of the input that caused it (build-fuzz/findings/).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-30}
shift || true
root=$PWD
out=$root/build-fuzz
launcher=()
if command -v ccache >/dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
# -O1 with line tables only: a quick build whose reports still name files and lines.
cmake -S . -B "$out" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -gline-tables-only" \
  -DCMAKE_CXX_COMPILER=clang++-14 -DROADMAP_FUZZ=ON -DBUILD_TESTING=OFF "${launcher[@]}" >/dev/null
cmake --build "$out" -j"$(nproc)" --target fuzz_all >/dev/null

targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  for source in tests/fuzz/*.cpp; do targets+=("$(basename "$source" .cpp)"); done
fi
export TMPDIR=$out/tmp ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1
if [ -x /usr/lib/llvm-14/bin/llvm-symbolizer ]; then export ASAN_SYMBOLIZER_PATH=/usr/lib/llvm-14/bin/llvm-symbolizer; fi
mkdir -p "$out/findings"
failed=0
for t in "${targets[@]}"; do
  max_len=$(sed -n 's|^// max_len: \([0-9]*\)$|\1|p' "tests/fuzz/$t.cpp")
  corpus=$out/corpus/$t
  rm -rf "$corpus" "$TMPDIR" && mkdir -p "$corpus" "$TMPDIR"
  if [ -d "tests/fuzz/corpus/$t" ]; then cp -R "tests/fuzz/corpus/$t/." "$corpus/"; fi
  dict=()
  if [ -f "tests/fuzz/$t.dict" ]; then dict=(-dict="tests/fuzz/$t.dict"); fi
  log=$out/$t.log
  rc=0
  "$out/tests/fuzz/fuzz_$t" "$corpus" "${dict[@]}" -max_total_time="$seconds" -max_len="${max_len:-4096}" \
    -rss_limit_mb=2048 -timeout=25 -print_final_stats=1 -artifact_prefix="$out/findings/$t-" >"$log" 2>&1 || rc=$?
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  cov=$(grep -o 'cov: [0-9]* ft: [0-9]*' "$log" | tail -1 || true)
  if [ "$rc" -eq 0 ]; then
    echo "fuzz $t: ${execs:-?} executions, $cov: no finding"
  else
    failed=1
    artifact=$(sed -n 's/.*Test unit written to \(.*\)$/\1/p' "$log" | tail -1)
    echo "fuzz $t: FINDING after ${execs:-?} executions (exit $rc): ${artifact:-see $log}"
    grep -m3 -E 'ERROR: |runtime error|fuzz finding' "$log" | sed 's/^/  /' || true
    echo "  log: $log; reproduce: $out/tests/fuzz/fuzz_$t ${artifact:-FILE}"
  fi
done
exit "$failed"
