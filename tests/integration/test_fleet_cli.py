"""roadmap-build --batch (docs/spec.md 12.3): a fleet of robots in one store, failures kept apart, kills survived."""
import glob
import json
import os
import re
import signal
import sqlite3
import subprocess
import time
import unittest

import harness as h


def run(*args):
    return subprocess.run(list(args), capture_output=True, text=True)


def describe(folder, file_name, **fields):
    path = os.path.join(folder, file_name)
    with open(path, "w") as f:
        json.dump(fields, f)
    return path


def fleet(folder, samples=8, cube=0.05):
    """Three robots of different section lengths and calibrations (docs/spec.md 1)."""
    os.makedirs(folder, exist_ok=True)
    disc = {"samples_per_actuator": samples, "cube_size": cube}
    describe(folder, "a.json", name="short", L=0.13, r=0.012,
             ellipse={"a": -0.58, "b": 0.565, "c": -0.574, "f": 0.000526},
             discretization=dict(disc, length_min=-0.034, length_max=0.034))
    describe(folder, "b.json", name="standard", L=0.15, sigma=0.003, discretization=disc)
    describe(folder, "c.json", name="long", L=0.17, r=0.013, sigma=0.005, gamma=0.0524,
             ellipse={"a": -0.572, "b": 0.59, "c": -0.579, "f": 0.00089},
             discretization=dict(disc, length_min=-0.0444, length_max=0.0444))


def listing(store):
    out = run(h.BUILD, "--out", store, "--list", "--json")
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)["roadmaps"]


def roadmap_verified(store):
    """The default robot's roadmap as the query tool loads it, every checksum verified."""
    out = subprocess.run([h.QUERY, "--data", store, "--endpoint", "roadmap"], input="{}", capture_output=True,
                         text=True)
    return out.returncode, json.loads(out.stdout) if out.returncode == 0 else out.stderr


def summary_of(path):
    with open(path) as f:
        return json.load(f)


def by_name(summary):
    """The summary's robots by name (the first with that name), or by source when unnamed."""
    out = {}
    for r in summary["robots"]:
        out.setdefault(r["name"] or r["source"], r)
    return out


def wait_for_line(proc, pattern, seen, timeout=300):
    """Reads proc's stderr until a line matches; returns the match."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        line = proc.stderr.readline()
        if not line:
            break
        seen.append(line)
        m = re.search(pattern, line)
        if m:
            return m
    raise AssertionError("no line matching %r in:\n%s" % (pattern, "".join(seen)))


def pid_gone(pid, timeout=10):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            with open("/proc/%d/stat" % pid) as f:
                if f.read().split(")")[-1].split()[0] == "Z":
                    return True
        except FileNotFoundError:
            return True
        time.sleep(0.05)
    return False


ROBOT_SCHEMA = os.path.join(h.SCHEMAS, "..", "robot.schema.json")
EXAMPLES = os.path.join(h.SCHEMAS, "..", "..", "examples", "fleet")


def robot_schema_errors(instance):
    import jsonschema
    with open(ROBOT_SCHEMA) as f:
        schema = json.load(f)
    return [e.message for e in jsonschema.Draft7Validator(schema).iter_errors(instance)]


class FleetCliTest(unittest.TestCase):
    def test_the_examples_and_the_catalogs_descriptions_follow_the_robot_schema(self):
        examples = sorted(glob.glob(os.path.join(EXAMPLES, "*.json")))
        self.assertEqual(len(examples), 5)
        lengths, sections = set(), []
        for path in examples:
            with open(path) as f:
                d = json.load(f)
            self.assertEqual(robot_schema_errors(d), [], path)
            if "sections" in d:  # arms of other section counts, each its own geometry
                sections.append(len(d["sections"]))
                continue
            self.assertEqual(d["discretization"]["samples_per_actuator"], 32, path)
            lengths.add(d["L"])
        self.assertEqual(len(lengths), 3)
        self.assertEqual(sorted(sections), [2, 4])
        # The schema refuses what the builder refuses.
        self.assertTrue(robot_schema_errors({"name": "Arm A"}))
        self.assertTrue(robot_schema_errors({"radius": 1}))
        self.assertTrue(robot_schema_errors({"discretization": {"samples_per_actuator": 1}}))
        for far in ({"L": 1e7}, {"r": 2}, {"sigma": 6}, {"gamma": 7}, {"ellipse": {"a": -2e6}},
                    {"discretization": {"length_max": 1.5}}):
            self.assertTrue(robot_schema_errors(far), far)
        # The catalog's canonical descriptions follow it too.
        root = h.fresh_dir("fleet-schema")
        fleet(os.path.join(root, "fleet"))
        out = run(h.BUILD, "--out", os.path.join(root, "store"), "--batch", os.path.join(root, "fleet"))
        self.assertEqual(out.returncode, 0, out.stderr)
        db = sqlite3.connect("file:%s?mode=ro" % os.path.join(root, "store", "catalog.sqlite"), uri=True)
        rows = db.execute("SELECT name, description FROM robots ORDER BY name").fetchall()
        db.close()
        self.assertEqual([r[0] for r in rows], ["long", "short", "standard"])
        for name, description in rows:
            d = json.loads(description)
            self.assertEqual(robot_schema_errors(d), [], name)
            self.assertEqual(d["name"], name)

    def test_batch_builds_each_robot_keeps_failures_apart_and_skips_on_a_second_run(self):
        root = h.fresh_dir("fleet-batch")
        folder, store = os.path.join(root, "fleet"), os.path.join(root, "store")
        fleet(folder)
        with open(os.path.join(folder, "broken.json"), "w") as f:
            f.write('{"name": "broken", "L": 0.1')
        describe(folder, "invalid.json", name="invalid", L=0.15, radius=0.01)
        describe(folder, "twin.json", name="short", L=0.14)
        describe(folder, "Bad Name.json", L=0.14)
        summary = os.path.join(root, "summary.json")
        out = run(h.BUILD, "--out", store, "--batch", folder, "--jobs", "2", "--threads", "2", "--summary", summary)
        self.assertEqual(out.returncode, 1, out.stderr)
        s = summary_of(summary)
        robots = by_name(s)
        self.assertEqual((s["built"], s["skipped"], s["failed"]), (3, 0, 4), out.stdout)
        for name in ("short", "standard", "long"):
            self.assertEqual(robots[name]["status"], "built", robots[name])
        failures = [r for r in s["robots"] if r["status"] == "failed"]
        errors = "\n".join(r["error"] for r in failures)
        self.assertIn("broken.json: not valid JSON", errors)
        self.assertIn("unknown field 'radius'", errors)
        self.assertIn("robot short is also described by", errors)
        self.assertIn("Bad Name.json: no \"name\", and the file name is not a valid robot name", errors)
        # The human summary names every robot and every failure.
        for word in ("short", "standard", "long", "broken.json", "invalid.json", "twin.json"):
            self.assertIn(word, out.stdout)
        # Each robot has its own roadmap, of its own fingerprint.
        rows = listing(store)
        self.assertEqual(sorted(r["robot"] for r in rows), ["long", "short", "standard"])
        self.assertEqual(len({r["fingerprint"] for r in rows}), 3)
        self.assertTrue(all(r["status"] == "complete" and r["on_disk"] for r in rows))
        # The first description of the folder (a.json) named the store's default robot.
        code, info = h.query_cli(store, "roadmap", {})
        self.assertEqual(info["robot"]["L"], 0.13)

        again = run(h.BUILD, "--out", store, "--batch", folder, "--json")
        self.assertEqual(again.returncode, 1, again.stderr)
        s2 = json.loads(again.stdout)
        self.assertEqual((s2["built"], s2["skipped"], s2["failed"]), (0, 3, 4))
        for name in ("short", "standard", "long"):
            self.assertEqual(by_name(s2)[name]["roadmap_id"], robots[name]["roadmap_id"])
        self.assertEqual(len(listing(store)), 3)

        # A changed calibration is a new fingerprint: only that robot is rebuilt; the others are skipped.
        describe(folder, "b.json", name="standard", L=0.15, sigma=0.004,
                 discretization={"samples_per_actuator": 8, "cube_size": 0.05})
        for bad in ("broken.json", "invalid.json", "twin.json", "Bad Name.json"):
            os.remove(os.path.join(folder, bad))
        third = run(h.BUILD, "--out", store, "--batch", folder, "--json", "--keep", "1")
        self.assertEqual(third.returncode, 0, third.stderr)
        s3 = json.loads(third.stdout)
        self.assertEqual((s3["built"], s3["skipped"], s3["failed"]), (1, 2, 0))
        self.assertEqual(by_name(s3)["standard"]["status"], "built")
        # Retention per robot: standard keeps one roadmap, the others keep theirs.
        rows = listing(store)
        complete = sorted(r["robot"] for r in rows if r["status"] == "complete")
        self.assertEqual(complete, ["long", "short", "standard"])
        self.assertEqual([r["status"] for r in rows if r["robot"] == "standard"], ["removed", "complete"])

    def test_files_that_are_not_descriptions_and_builds_beyond_the_budget_fail_alone(self):
        root = h.fresh_dir("fleet-hostile")
        folder, store = os.path.join(root, "fleet"), os.path.join(root, "store")
        os.makedirs(folder)
        describe(folder, "a.json", name="small", discretization={"samples_per_actuator": 8, "cube_size": 0.05})
        os.mkdir(os.path.join(folder, "x.json"))
        os.mkfifo(os.path.join(folder, "pipe.json"))  # never opened for writing: reading it would block
        with open(os.path.join(folder, "big.json"), "w") as f:
            f.write('{"name": "big", "L": 0.15%s}' % (" " * (1 << 20)))
        describe(folder, "huge.json", name="huge", discretization={"samples_per_actuator": 40})
        describe(folder, "wide.json", name="wide", L=5, discretization={"cube_size": 0.0001})
        describe(folder, "far.json", name="far", L=1e7)
        summary = os.path.join(root, "summary.json")
        out = subprocess.run([h.BUILD, "--out", store, "--batch", folder, "--memory-budget", "1G", "--summary",
                              summary], capture_output=True, text=True, timeout=120)
        self.assertEqual(out.returncode, 1, out.stderr)
        s = summary_of(summary)
        self.assertEqual((s["built"], s["failed"]), (1, 6), s)
        self.assertEqual(by_name(s)["small"]["status"], "built")
        errors = {os.path.basename(r["source"]): r["error"] for r in s["robots"] if r["status"] == "failed"}
        self.assertIn("x.json: a directory", errors["x.json"])
        self.assertIn("pipe.json: a FIFO", errors["pipe.json"])
        self.assertIn("larger than 1048576 bytes", errors["big.json"])
        self.assertIn("'L' is 1e+07, outside its physical range", errors["far.json"])
        huge = errors["huge.json"]
        self.assertRegex(huge, r"estimated peak memory [0-9.]+ GiB exceeds the memory budget 1\.0 GiB")
        n = int(re.search(r"at most (\d+) samples per actuator would fit", huge).group(1))
        self.assertLess(n, 40)
        self.assertRegex(errors["wide.json"], r"estimated peak memory [0-9.]+ [TPE]iB exceeds the memory budget 1\.0 GiB: "
                                              r"not built; no samples per actuator fit: a larger cube_size")
        self.assertIn("--memory-budget of at least", huge)
        self.assertNotIn("killed by signal", out.stderr)
        self.assertEqual([r["robot"] for r in listing(store)], ["small"])

        single = subprocess.run([h.BUILD, "--out", store, "--robot", os.path.join(folder, "huge.json"),
                                 "--memory-budget", "1G"], capture_output=True, text=True, timeout=60)
        self.assertEqual(single.returncode, 1, single.stderr)
        self.assertIn("robot huge: its estimated peak memory", single.stderr)
        for name, what in (("pipe.json", "a FIFO"), ("x.json", "a directory")):
            single = subprocess.run([h.BUILD, "--out", store, "--robot", os.path.join(folder, name)],
                                    capture_output=True, text=True, timeout=60)
            self.assertEqual(single.returncode, 2, single.stderr)
            self.assertIn("%s: %s" % (name, what), single.stderr)
        self.assertEqual([r["robot"] for r in listing(store)], ["small"])

    def test_a_batch_list_file_and_the_flags_as_fallbacks(self):
        root = h.fresh_dir("fleet-list")
        store = os.path.join(root, "store")
        os.makedirs(os.path.join(root, "d"))
        describe(os.path.join(root, "d"), "arm-x.json", L=0.12)     # no name: named after the file
        describe(root, "y.json", name="arm-y", L=0.16, discretization={"cube_size": 0.1})
        describe(root, "z.json", name="arm-z", L=0.16, discretization={"samples_per_actuator": 6})
        with open(os.path.join(root, "list.txt"), "w") as f:
            f.write("# the fleet\n\nd/arm-x.json\n  %s  \nz.json\nmissing.json\n" % os.path.join(root, "y.json"))
        out = run(h.BUILD, "--out", store, "--batch", os.path.join(root, "list.txt"), "--samples", "5",
                  "--cube", "0.1", "--json")
        self.assertEqual(out.returncode, 1, out.stderr)
        s = by_name(json.loads(out.stdout))
        self.assertEqual([r["source"] for r in json.loads(out.stdout)["robots"]],
                         [os.path.join(root, p) for p in ("d/arm-x.json", "y.json", "z.json", "missing.json")])
        self.assertEqual(s["arm-x"]["status"], "built")
        self.assertEqual(s["arm-y"]["status"], "built")
        self.assertEqual(s["arm-z"]["status"], "failed")
        # A flag is never silently ignored: a description that says otherwise is refused.
        self.assertIn("--samples 5: the description's discretization.samples_per_actuator is 6", s["arm-z"]["error"])
        self.assertIn("missing.json: cannot open", s[os.path.join(root, "missing.json")]["error"])
        rows = {r["robot"]: r for r in listing(store)}
        self.assertEqual(rows["arm-x"]["samples_per_actuator"], 5)   # from --samples
        self.assertEqual(rows["arm-x"]["cube_size"], 0.1)             # from --cube
        self.assertEqual(rows["arm-y"]["cube_size"], 0.1)
        out = run(h.BUILD, "--out", store, "--robot", os.path.join(root, "z.json"), "--samples", "5")
        self.assertEqual(out.returncode, 2)
        self.assertIn("discretization.samples_per_actuator is 6", out.stderr)
        out = run(h.BUILD, "--out", store, "--robot", os.path.join(root, "z.json"), "--name", "other")
        self.assertEqual(out.returncode, 2)
        self.assertIn("--name other: the description names its robot arm-z", out.stderr)
        out = run(h.BUILD, "--out", store, "--batch", root, "--name", "x")
        self.assertEqual(out.returncode, 2)
        self.assertIn("--name does not go with --batch", out.stderr)
        out = run(h.BUILD, "--out", store, "--set-default", "arm-y")
        self.assertEqual(out.returncode, 0, out.stderr)
        code, info = h.query_cli(store, "roadmap", {})
        self.assertEqual(info["robot"]["L"], 0.16)
        out = run(h.BUILD, "--out", store, "--set-default", "nobody")
        self.assertEqual(out.returncode, 2)
        self.assertIn("no robot nobody", out.stderr)

    def test_a_killed_build_leaves_the_others_built_and_a_rerun_builds_only_it(self):
        root = h.fresh_dir("fleet-kill-one")
        folder, store = os.path.join(root, "fleet"), os.path.join(root, "store")
        fleet(folder, samples=24, cube=0.02)
        summary = os.path.join(root, "summary.json")
        proc = subprocess.Popen([h.BUILD, "--out", store, "--batch", folder, "--jobs", "1", "--threads", "1",
                                 "--summary", summary], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        seen = []
        pid = int(wait_for_line(proc, r"\[standard\] building \(pid (\d+)", seen).group(1))
        wait_for_line(proc, r"\[standard\] counting", seen)
        os.kill(pid, signal.SIGKILL)
        rest = proc.communicate(timeout=600)
        self.assertEqual(proc.returncode, 1, "".join(seen) + rest[1])
        s = by_name(summary_of(summary))
        self.assertEqual(s["short"]["status"], "built")
        self.assertEqual(s["long"]["status"], "built")
        self.assertEqual(s["standard"]["status"], "failed")
        self.assertIn("killed by signal 9", s["standard"]["error"])
        statuses = {r["robot"]: r["status"] for r in listing(store)}
        self.assertEqual(statuses, {"short": "complete", "long": "complete", "standard": "abandoned"})
        again = run(h.BUILD, "--out", store, "--batch", folder, "--threads", "1", "--json")
        self.assertEqual(again.returncode, 0, again.stderr)
        s2 = json.loads(again.stdout)
        self.assertEqual((s2["built"], s2["skipped"]), (1, 2))
        self.assertEqual(by_name(s2)["standard"]["status"], "built")
        self.assertEqual(os.listdir(os.path.join(store, "roadmaps")).count(".tmp-"), 0)
        self.assertFalse([d for d in os.listdir(os.path.join(store, "roadmaps")) if d.startswith(".")])

    def test_a_batch_killed_midway_run_again_completes_with_no_corrupt_roadmap(self):
        root = h.fresh_dir("fleet-kill-batch")
        folder, store = os.path.join(root, "fleet"), os.path.join(root, "store")
        fleet(folder, samples=24, cube=0.02)
        proc = subprocess.Popen([h.BUILD, "--out", store, "--batch", folder, "--jobs", "1", "--threads", "1"],
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        seen = []
        wait_for_line(proc, r"\[short\] built roadmap", seen)
        child = int(wait_for_line(proc, r"\[standard\] building \(pid (\d+)", seen).group(1))
        wait_for_line(proc, r"\[standard\] counting", seen)
        proc.send_signal(signal.SIGKILL)
        proc.communicate(timeout=60)
        # The batch's builds die with it: nothing keeps building, or holding the store's lock.
        self.assertTrue(pid_gone(child), "the build of the killed batch is still running")
        again = run(h.BUILD, "--out", store, "--batch", folder, "--threads", "1", "--json")
        self.assertEqual(again.returncode, 0, again.stderr)
        s = by_name(json.loads(again.stdout))
        self.assertEqual(s["short"]["status"], "skipped")
        self.assertEqual(s["standard"]["status"], "built")
        self.assertEqual(s["long"]["status"], "built")
        rows = listing(store)
        self.assertEqual(sorted(r["robot"] for r in rows if r["status"] == "complete"), ["long", "short", "standard"])
        self.assertTrue(all(r["status"] in ("complete", "abandoned") for r in rows), rows)
        self.assertFalse([d for d in os.listdir(os.path.join(store, "roadmaps")) if d.startswith(".")])
        # Every complete roadmap loads with its checksums verified (the query tool opens the default robot's;
        # the others are made the default in turn).
        for name in ("short", "standard", "long"):
            self.assertEqual(run(h.BUILD, "--out", store, "--set-default", name).returncode, 0)
            code, info = roadmap_verified(store)
            self.assertEqual(code, 0, info)
            self.assertEqual(info["id"], s[name]["roadmap_id"])


if __name__ == "__main__":
    unittest.main()
