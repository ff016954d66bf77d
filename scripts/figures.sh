#!/usr/bin/env bash
# Every benchmark figure of the README, on the full default roadmap, into bench/out/ (JSON) and
# docs/figures/ (table and pictures). Run it on an otherwise idle machine: it takes about 15 minutes on 2 cores.
#   scripts/figures.sh [DATA]      (default ./data, built if missing)
# CASES (1000), REF_CASES (100), KIND_CASES (200) and PORT (8093) may be set in the environment.
set -euo pipefail
cd "$(dirname "$0")/.."
DATA="${1:-$PWD/data}"
BIN="${BUILD:-$PWD/build}"
CASES="${CASES:-1000}" REF_CASES="${REF_CASES:-100}" KIND_CASES="${KIND_CASES:-200}" PORT="${PORT:-8093}"
OUT=bench/out
mkdir -p "$OUT"
"$BIN/builder/roadmap-build" --out "$DATA" --if-missing >/dev/null
bench() { echo "+ roadmap-bench $*" >&2; "$BIN/bench/roadmap-bench" --data "$DATA" "$@" 2>/dev/null; }

# Table 1 in process (the planner alone), the same cases through the server's engine in process
# (parse, plan, refine "cubes", render) and through HTTP (server and client share the 2 cores).
bench --cases "$CASES" --json "$OUT/bench.json"
bench --cases "$CASES" --no-ik --engine --mode cubes --json "$OUT/bench_engine.json"
# The default answer ("auto") beside OMPL's RRT-Connect + PathSimplifier on the same cases, in one run.
bench --cases "$CASES" --no-ik --engine --peer ompl --json "$OUT/default_vs_ompl.json"
"$BIN/server/roadmap-server" --data "$DATA" --port "$PORT" 2>"$OUT/server.log" &
server=$!
trap 'kill $server 2>/dev/null || true' EXIT
for _ in $(seq 1 600); do
  curl -sf "http://127.0.0.1:$PORT/v1/health" | grep -q '"roadmap"' && break
  sleep 0.1
done
bench --cases "$CASES" --no-ik --server "127.0.0.1:$PORT" --mode cubes --json "$OUT/bench_http.json"
kill "$server"
wait "$server" || true
trap - EXIT

# What the pruning buys: the vectorized all-pairs reference on the first cases.
bench --cases "$REF_CASES" --no-ik --reference --json "$OUT/reference.json"
# Obstacle kinds, and one 20,000-point cloud per case.
bench --sets obstacles --cases "$KIND_CASES" --no-ik --obstacle-kind sphere,box,capsule,points --json "$OUT/kinds.json"
bench --sets obstacles --cases "$KIND_CASES" --no-ik --obstacle-kind points --cloud-points 20000 --json "$OUT/cloud20k.json"

/usr/bin/python3 scripts/report.py "$OUT/bench.json" --http "$OUT/bench_http.json" --engine "$OUT/bench_engine.json" --reference "$OUT/reference.json" \
  --data "$DATA" --figures docs/figures > docs/figures/table.md
cp "$OUT/bench.json" docs/figures/bench.json
echo "figures: bench/out/*.json, docs/figures/table.md, docs/figures/*.png" >&2
