#!/usr/bin/env bash
# Builds the unit tests and the executables under AddressSanitizer and UndefinedBehaviorSanitizer (clang-14)
# into build-sanitize/, runs the unit tests there (but those SANITIZE_SKIP matches), then the integration
# suites SANITIZE_SUITES (default: test_server test_hostile) against the sanitized roadmap-server and -build.
#   scripts/sanitize.sh
# Any sanitizer report fails the run (undefined behaviour aborts; leaks fail the process at exit).
set -euo pipefail
cd "$(dirname "$0")/.."
out=$PWD/build-sanitize
suites=${SANITIZE_SUITES:-test_server test_hostile}
launcher=()
if command -v ccache >/dev/null && [ -z "${CCACHE_DISABLE:-}" ]; then
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi
flags="-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined"
# -O1 with line tables only: a quick build whose reports still name files and lines.
cmake -S . -B "$out" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++-14 \
  -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -gline-tables-only" \
  "${launcher[@]}" >/dev/null
# Only what the tests run: every unit test executable (*_test) and the three executables.
mapfile -t tests < <(cmake --build "$out" --target help | sed -n 's/^\.\.\. \([A-Za-z0-9_]*_test\)$/\1/p')
cmake --build "$out" -j"$(nproc)" --target roadmap-build roadmap-server roadmap-query "${tests[@]}" >/dev/null

export ASAN_OPTIONS=detect_leaks=1:abort_on_error=0 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
if [ -x /usr/lib/llvm-14/bin/llvm-symbolizer ]; then export ASAN_SYMBOLIZER_PATH=/usr/lib/llvm-14/bin/llvm-symbolizer; fi
cd "$out"
rm -rf tests/scratch/*  # the servers' logs of this run only, read below
# Unit tests but the brute-force comparisons and the two slowest planner sweeps (minutes each when instrumented;
# the Release build runs them).
slow=${SANITIZE_SKIP:-BruteForce|IkBaselineReportsCollisionsHonestly|ExcludesMotionsThroughObstaclesExactly}
ctest --output-on-failure -j"$(nproc)" --timeout 900 -L unit -E "$slow"
ctest --output-on-failure -j"$(nproc)" --timeout 900 -R "^integration\.($(echo "$suites" | tr ' ' '|'))\$"
# A server whose exit status a test does not check still leaves its report in its log.
if grep -rlE 'ERROR: (Address|Leak)Sanitizer|runtime error:' tests/scratch; then
  echo "sanitize: sanitizer reports in the logs above" >&2
  exit 1
fi
echo "sanitize: no sanitizer report"
