#!/usr/bin/python3
"""Where a query's CPU time goes: samples `roadmap-bench` (in process) with perf and sums the
samples by stage of the pipeline. Startup (loading and verifying the roadmap) is left out.

    scripts/profile_split.py --data data --cases 200 --sets no_obstacles

Needs perf (Debian package linux-perf). Prints a markdown table: stage, share of the query's samples.
"""
import argparse
import os
import re
import subprocess
import sys
import tempfile

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
# First match wins: symbol pattern -> stage.
STAGES = [
    (r"hashBytes|verify|Roadmap::open|checksum", None),  # startup: not part of a query
    (r"relaxRun|tile::.*relax", "relaxation: kernel (float screen + exact double recheck)"),
    (r"mayImprove|bounds<|relaxTile|relaxLayerTiled|introsort|gatherSources|screenSlack|loadTile", "relaxation: block bounds, ordering of blocks, tile set-up"),
    (r"kdOrder|introselect|nth_element", "relaxation: k-d ordering of layers"),
    (r"bestSource|leafWeights|relaxAgain|SourceBlocks|pair<double, unsigned int>", "re-relaxation after rejected motions"),
    (r"inCollision|pointToArc|pointToSegment|SampleSet::pose|collides|distanceTo|arcCloser|fartherThan|coversBox|"
     r"hypot|sincos|atan2|__sin|__cos|nanoflann|Obstacle|Box|Capsule|Points|Sphere", "collision purge and motion checks"),
    (r"MotionSearch|certify|checkMotion|checkPath|motion", "collision purge and motion checks"),
    (r"shortestCubePath|findCubePath|CubeGrid|usable|freeConfigs|configsIn|checkIds", "cube search"),
    (r"Planner::feature|pointsOf|Feature", "layer set-up (features)"),
    (r"nlohmann|json|dump|parse", "JSON"),
]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--data", required=True)
    ap.add_argument("--cases", type=int, default=200)
    ap.add_argument("--sets", default="no_obstacles")
    ap.add_argument("--bench", default=os.path.join(ROOT, "build", "bench", "roadmap-bench"))
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        data = os.path.join(tmp, "perf.data")
        subprocess.run(["perf", "record", "-q", "-F", "2000", "-o", data, args.bench, "--data", args.data,
                        "--cases", str(args.cases), "--sets", args.sets, "--no-ik"],
                       check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        out = subprocess.run(["perf", "report", "-i", data, "--no-children", "--sort", "symbol", "-g", "none",
                              "--stdio"], check=True, capture_output=True, text=True).stdout
    totals, other, startup = {}, 0.0, 0.0
    for line in out.splitlines():
        m = re.match(r"\s*([\d.]+)%\s+\[[.k]\]\s+(.*)", line)
        if not m:
            continue
        share, symbol = float(m.group(1)), m.group(2)
        stage = next((stage for pattern, stage in STAGES if re.search(pattern, symbol)), "other")
        if stage is None:
            startup += share
        elif stage == "other":
            other += share
        else:
            totals[stage] = totals.get(stage, 0.0) + share
    query = sum(totals.values()) + other
    print("| stage | share of query CPU |")
    print("|---|---|")
    for stage, share in sorted(totals.items(), key=lambda kv: -kv[1]):
        print("| %s | %.1f%% |" % (stage, 100 * share / query))
    print("| other (kernel, allocation, threads) | %.1f%% |" % (100 * other / query))
    print("\n(%s, %d cases; startup, %.1f%% of all samples, left out)" % (args.sets, args.cases, startup),
          file=sys.stderr)


if __name__ == "__main__":
    main()
