#!/usr/bin/python3
"""Turns a roadmap-bench JSON report into the README's Table 1 (markdown, on stdout) and,
with --figures DIR, the pictures: latency distributions and the arm along both planners'
paths for an obstacle-free case and a case with obstacles where the IK baseline fails.

    scripts/report.py bench/out/bench.json --data data --figures docs/figures > bench/out/table.md

Needs Debian's python3-matplotlib (for --figures) and build/server/roadmap-query.
"""
import argparse
import json
import os
import subprocess
import sys

PAPER = {"no_obstacles": {"ik_rate": 74.0, "ik_s": 0.01, "alg_rate": 100.0, "alg_s": 75.43},
         "obstacles": {"ik_rate": 68.67, "ik_s": 0.45, "alg_rate": 100.0, "alg_s": 85.55}}
NAMES = {"no_obstacles": "No obstacles", "obstacles": "Obstacles"}


def table(report):
    rows = ["| Scenario | # Cases | no path | IK rate | IK time (mean / median / p95 s) | Alg rate | "
            "Alg time (mean / median / p95 s) | paper: IK rate, time | paper: Alg rate, time |",
            "|---|---|---|---|---|---|---|---|---|"]
    for key in ("no_obstacles", "obstacles"):
        s = report["sets"].get(key)
        if not s:
            continue
        p, ik, alg = PAPER[key], s.get("ik", {}), s["alg"]
        ik_cell = ("%.1f%%" % (100 * ik["success_rate"]), "%.4f / %.4f / %.4f" % (ik["mean_s"], ik["median_s"], ik["p95_s"])) \
            if ik else ("-", "-")
        rows.append("| %s | %d | %d | %s | %s | %.1f%% | %.3f / %.3f / %.3f | %.2f%%, %.2f s | %.0f%%, %.2f s |" % (
            NAMES[key], s["cases"], s["no_path"], ik_cell[0], ik_cell[1], 100 * alg["success_rate"],
            alg["mean_s"], alg["median_s"], alg["p95_s"], p["ik_rate"], p["ik_s"], p["alg_rate"], p["alg_s"]))
    b = report.get("build")
    if b:
        rows.append("")
        rows.append("Build: %.1f s wall, peak RSS %.0f MiB, %.2f GB on disk, %d configurations, %d non-empty cubes "
                    "(paper: 10 minutes on 6 cores)." % (b["wall_s"], b["peak_rss_bytes"] / 2 ** 20,
                                                         b["bytes_on_disk"] / 1e9, b["configurations"],
                                                         b["nonempty_cubes"]))
    return "\n".join(rows)


def median(xs):
    xs = sorted(xs)
    n = len(xs)
    return (xs[(n - 1) // 2] + xs[n // 2]) / 2 if n else float("nan")


def speed_lines(report, http=None, reference=None, engine=None):
    """Through HTTP, against the paper and against the all-pairs reference, per set."""
    lines = []
    for key in ("no_obstacles", "obstacles"):
        s = report["sets"].get(key)
        if not s:
            continue
        alg = s["alg"]
        parts = ["%s: %.0fx faster than the paper's %.2f s at the mean (%.0fx at our median)" % (
            NAMES[key], PAPER[key]["alg_s"] / alg["mean_s"], PAPER[key]["alg_s"], PAPER[key]["alg_s"] / alg["median_s"])]
        h = (http or {}).get("sets", {}).get(key)
        e = (engine or {}).get("sets", {}).get(key)
        if e:
            parts.append("the server's whole work in process (parse, plan, refine \"cubes\", render) median %.1f ms, "
                         "p95 %.1f ms" % (1e3 * e["alg"]["median_s"], 1e3 * e["alg"]["p95_s"]))
        if h:
            parts.append("through HTTP median %.1f ms, p95 %.1f ms" % (1e3 * h["alg"]["median_s"], 1e3 * h["alg"]["p95_s"]))
        r = (reference or {}).get("sets", {}).get(key)
        if r:
            pairs = [(a["alg_s"], b["alg_s"]) for a, b in zip(r["per_case"], s["per_case"])
                     if a["alg_status"] == "ok" and b["alg_status"] == "ok"]
            parts.append("the vectorized all-pairs reference takes %.1f ms at the median of the first %d cases, "
                         "the pruned one is %.1fx faster (median of per-case ratios)" % (
                             1e3 * median([a for a, _ in pairs]), r["cases"], median([a / b for a, b in pairs])))
        lines.append("- " + "; ".join(parts) + ".")
    return "\n".join(lines)


def query(binary, data, endpoint, body):
    out = subprocess.run([binary, "--data", data, "--endpoint", endpoint, "--no-verify"],
                         input=json.dumps(body), capture_output=True, text=True, check=False)
    return json.loads(out.stdout)


def figures(report, data, out_dir, query_bin):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    os.makedirs(out_dir, exist_ok=True)

    fig, axes = plt.subplots(1, 2, figsize=(11, 4), sharey=True)
    for ax, key in zip(axes, ("no_obstacles", "obstacles")):
        cases = report["sets"][key]["per_case"]
        alg = [c["alg_s"] * 1000 for c in cases if c["alg_status"] == "ok"]
        ik = [c["ik_s"] * 1000 for c in cases if "ik_s" in c]
        bins = np.logspace(-2, 4, 60)
        ax.hist(ik, bins=bins, alpha=0.6, label="IK baseline (%d)" % len(ik), color="tab:red")
        ax.hist(alg, bins=bins, alpha=0.6, label="roadmap planner (%d)" % len(alg), color="tab:blue")
        ax.set_xscale("log")
        ax.set_xlabel("query time [ms]")
        ax.set_title(NAMES[key])
        ax.legend()
    axes[0].set_ylabel("cases")
    fig.suptitle("Latency per query, %s, %d threads" % (report.get("transport", "in-process"), report["threads"]))
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "latency.png"), dpi=110)
    plt.close(fig)

    for key in ("no_obstacles", "obstacles"):
        cases = report["sets"][key]["per_case"]
        pick = next((c for c in cases if c["alg_status"] == "ok" and c.get("ik_status", "ok") != "ok"
                     and c["layers"] > 15), None) or next((c for c in cases if c["alg_status"] == "ok"), None)
        if pick is None:
            continue
        _, goal = None, query(query_bin, data, "fk", {"config": {"id": pick["goal_id"]}})["tip"]
        req = {"start": {"id": pick["start_id"]}, "goal": {"point": goal}, "obstacles": pick["spheres"],
               "options": {"include_backbone": True, "timeout_ms": 60000}}
        plan = query(query_bin, data, "plan", req)
        ik = query(query_bin, data, "ik", req)
        fig = plt.figure(figsize=(12, 5.5))
        for i, (title, ans, color) in enumerate((("roadmap planner: %s, cost %.2f rad" % (plan["status"], plan.get("cost", 0)), plan, "tab:blue"),
                                                 ("IK baseline: %s (%s), cost %.2f rad" % (ik["status"], ik.get("reason", "reached"), ik["cost"]), ik, "tab:red"))):
            ax = fig.add_subplot(1, 2, i + 1, projection="3d")
            wps = ans.get("waypoints", [])
            shown = wps if len(wps) <= 12 else [wps[int(k)] for k in np.linspace(0, len(wps) - 1, 12)]
            for k, w in enumerate(shown):
                b = np.array(w["backbone"])
                shade = 0.25 + 0.75 * k / max(1, len(shown) - 1)
                ax.plot(b[:, 0], b[:, 1], b[:, 2], color=color, alpha=shade, lw=1.5)
            tips = np.array([w["tip"] for w in wps])
            ax.plot(tips[:, 0], tips[:, 1], tips[:, 2], color="k", lw=0.8, ls="--")
            ax.scatter(*goal, color="green", s=40, label="goal")
            ax.scatter(*tips[0], color="black", s=25, label="start tip")
            for s in pick["spheres"]:
                u, v = np.mgrid[0:2 * np.pi:24j, 0:np.pi:12j]
                c, r = s["center"], s["radius"]
                ax.plot_wireframe(c[0] + r * np.cos(u) * np.sin(v), c[1] + r * np.sin(u) * np.sin(v),
                                  c[2] + r * np.cos(v), color="gray", alpha=0.25, lw=0.5)
            ax.set_xlim(-0.45, 0.45)
            ax.set_ylim(-0.45, 0.45)
            ax.set_zlim(-0.3, 0.5)
            ax.set_xlabel("x [m]")
            ax.set_ylabel("y [m]")
            ax.set_zlabel("z [m]")
            ax.set_title(title, fontsize=10)
            ax.legend(loc="upper left", fontsize=8)
        fig.suptitle("%s: start id %d, goal tip of id %d" % (NAMES[key], pick["start_id"], pick["goal_id"]))
        fig.tight_layout()
        fig.savefig(os.path.join(out_dir, "case_%s.png" % key), dpi=110)
        plt.close(fig)


def quality_table(report, solver="newton"):
    """The README's "Path quality" table from a report of roadmap-bench --refine."""
    rows = ["| Scenario | refine | cases | cost / exact answer (median, p90) | <= IK cost (of cases IK reaches) | "
            "colliding motions | refused motions (backed off) | refine time wall median / p95 ms | CPU median / p95 ms |",
            "|---|---|---|---|---|---|---|---|---|"]
    for key in ("no_obstacles", "obstacles"):
        q = report["sets"].get(key, {}).get("quality", {}).get(solver)
        if not q:
            continue
        for mode in ("cubes", "free"):
            m = q[mode]
            rows.append("| %s | %s | %d | %.3f, %.3f | %.1f%% of %d | %d | %d | %.1f / %.1f | %.1f / %.1f |" % (
                NAMES[key], mode, m["cases"], m["median_cost_ratio"], m["p90_cost_ratio"], 100 * m["at_or_below_ik"],
                m["cases_with_ik"], m["colliding_motions"], m["motions_rejected"], m["median_ms"], m["p95_ms"],
                m["median_cpu_ms"], m["p95_cpu_ms"]))
    return "\n".join(rows)


def draw_arm_path(ax, ans, color, spheres, goal):
    import numpy as np
    wps = ans.get("waypoints", [])
    shown = wps if len(wps) <= 12 else [wps[int(k)] for k in np.linspace(0, len(wps) - 1, 12)]
    for k, w in enumerate(shown):
        b = np.array(w["backbone"])
        ax.plot(b[:, 0], b[:, 1], b[:, 2], color=color, alpha=0.25 + 0.75 * k / max(1, len(shown) - 1), lw=1.5)
    tips = np.array([w["tip"] for w in wps])
    ax.plot(tips[:, 0], tips[:, 1], tips[:, 2], color="k", lw=0.8, ls="--")
    ax.scatter(*goal, color="green", s=40, label="goal")
    ax.scatter(*tips[0], color="black", s=25, label="start tip")
    for s in spheres:
        u, v = np.mgrid[0:2 * np.pi:24j, 0:np.pi:12j]
        c, r = s["center"], s["radius"]
        ax.plot_wireframe(c[0] + r * np.cos(u) * np.sin(v), c[1] + r * np.sin(u) * np.sin(v), c[2] + r * np.cos(v),
                          color="gray", alpha=0.25, lw=0.5)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")


def quality_figure(report, data, out_dir, query_bin, key="obstacles"):
    """One case drawn from the backbones: exact layered answer, both refinements, IK baseline."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    cases = [c for c in report["sets"][key]["per_case"] if "quality" in c and "ik_cost" in c["quality"]]
    if not cases:
        return
    # A typical case: the one whose "cubes" ratio is nearest the set's median, among paths of 20+ layers.
    med = report["sets"][key]["quality"]["newton"]["cubes"]["median_cost_ratio"]
    pick = min((c for c in cases if c["layers"] >= 20) or cases,
               key=lambda c: abs(c["quality"]["refine"]["newton"]["cubes"]["cost"] / c["quality"]["none_cost"] - med))
    goal = query(query_bin, data, "fk", {"config": {"id": pick["goal_id"]}})["tip"]
    base = {"start": {"id": pick["start_id"]}, "goal": {"point": goal}, "obstacles": pick["spheres"]}
    answers = []
    for mode, color in (("none", "tab:blue"), ("cubes", "tab:purple"), ("free", "tab:green")):
        ans = query(query_bin, data, "plan", dict(base, options={"include_backbone": True, "timeout_ms": 60000, "refine": mode}))
        answers.append(("refine %s: cost %.2f, %d waypoints" % (mode, ans["cost"], len(ans["waypoints"])), ans, color))
    ik = query(query_bin, data, "ik", dict(base, options={"include_backbone": True, "timeout_ms": 60000}))
    answers.append(("IK baseline: %s, cost %.2f, %d iterates" % (ik["status"], ik["cost"], len(ik["waypoints"])), ik, "tab:red"))
    fig = plt.figure(figsize=(16, 4.8))
    for i, (title, ans, color) in enumerate(answers):
        ax = fig.add_subplot(1, 4, i + 1, projection="3d")
        draw_arm_path(ax, ans, color, pick["spheres"], goal)
        ax.set_title(title, fontsize=9)
        ax.view_init(elev=20, azim=-60)
    fig.suptitle("%s: start id %d, goal tip of id %d (angles metric, rad)" % (NAMES[key], pick["start_id"], pick["goal_id"]))
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "path_quality.png"), dpi=100)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("report")
    ap.add_argument("--data", help="the roadmap store the report was made on (for --figures)")
    ap.add_argument("--figures", help="directory for the PNG files")
    ap.add_argument("--quality", action="store_true",
                    help="print the path-quality table (a report of roadmap-bench --refine) and, with --figures, "
                         "draw only path_quality.png")
    ap.add_argument("--http", help="a report of the same cases through HTTP (roadmap-bench --server)")
    ap.add_argument("--engine", help="a report of the same cases through the engine in process (roadmap-bench --engine)")
    ap.add_argument("--reference", help="a report of roadmap-bench --reference on the first cases")
    ap.add_argument("--query", default=os.path.join(os.path.dirname(__file__), "..", "build", "server", "roadmap-query"))
    a = ap.parse_args()
    report = json.load(open(a.report))
    if a.quality:
        print(quality_table(report))
        if a.figures:
            os.makedirs(a.figures, exist_ok=True)
            quality_figure(report, a.data, a.figures, a.query)
        return
    print(table(report))
    if a.http or a.reference or a.engine:
        print("")
        print(speed_lines(report, json.load(open(a.http)) if a.http else None,
                          json.load(open(a.reference)) if a.reference else None,
                          json.load(open(a.engine)) if a.engine else None))
    if a.figures:
        if not a.data:
            sys.exit("--figures needs --data")
        figures(report, a.data, a.figures, a.query)


if __name__ == "__main__":
    main()
