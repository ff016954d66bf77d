"""One server for a fleet of named robots (docs/spec.md 12.3), on loopback: three robots of different section
lengths and calibrations in one store, each answering from its own model (checked against reference_model.py,
written from the spec), an unknown robot 404, a damaged robot unready while the others answer, a rebuild of one
robot picked up by SIGHUP under load without a failed request, and a store from before named robots answering
its unprefixed routes as a one-robot server."""
import json
import math
import os
import re
import shutil
import signal
import subprocess
import threading
import time
import unittest

import harness as h
import reference_model as ref

CLIENT_SRC = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))),
                          "clients", "python", "src")

DISC = {"samples_per_actuator": 8, "cube_size": 0.05}
DEFAULT_ELLIPSE = {"a": -0.5766, "b": 0.5789, "c": -0.5766, "d": 0.0, "e": 0.0, "f": 0.0007}
# Sections of 15, 12 and 18 cm; the calibrations differ in the ellipse, r, sigma and gamma.
ROBOTS = {
    "alpha": {"L": 0.15},
    "bravo": {"L": 0.12, "sigma": 0.01, "ellipse": {"f": 0.0005}},
    "charlie": {"L": 0.18, "r": 0.011, "gamma": 0.4, "ellipse": {"b": 0.5, "f": 0.0009}},
}


def model(name):
    """The full description of a robot of ROBOTS, defaults filled in from docs/spec.md 1."""
    given = ROBOTS[name]
    return {"L": given["L"], "r": given.get("r", 0.0125), "sigma": given.get("sigma", 0.0),
            "gamma": given.get("gamma", 0.0), "ellipse": dict(DEFAULT_ELLIPSE, **given.get("ellipse", {}))}


def write_descriptions(folder, names=ROBOTS):
    os.makedirs(folder, exist_ok=True)
    for name in names:
        with open(os.path.join(folder, name + ".json"), "w") as f:
            json.dump(dict(ROBOTS[name], name=name, discretization=DISC), f)
    return folder


def build_fleet(store, folder):
    subprocess.run([h.BUILD, "--out", store, "--batch", folder, "--json"], check=True, capture_output=True, text=True)


def serve_fleet(name, *args):
    """The three robots' descriptions, their store and a server on it, in a fresh scratch directory:
    (that directory, folder, store, server)."""
    root = h.fresh_dir(name)
    folder = write_descriptions(os.path.join(root, "robots"))
    store = os.path.join(root, "store")
    build_fleet(store, folder)
    return root, folder, store, h.Server(store, *args)


def rebuild(store, folder, name):
    out = subprocess.run([h.BUILD, "--out", store, "--robot", os.path.join(folder, name + ".json"), "--json"],
                         check=True, capture_output=True, text=True)
    return json.loads(out.stdout)["id"]


def robots(port):
    status, _, ans = h.request_json(port, "GET", "/v1/robots")
    assert status == 200, ans
    return {r["name"]: r for r in ans["robots"]}, ans


def robot_shards(store, roadmap_id):
    return sorted(p for p in h.shard_files(store) if os.sep + roadmap_id + os.sep in p)


class FleetTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        _, cls.folder, cls.store, cls.server = serve_fleet("fleet")

    @classmethod
    def tearDownClass(cls):
        cls.server.stop()

    def post(self, robot, endpoint, body):
        path = "/v1/%s" % endpoint if robot is None else "/v1/robots/%s/%s" % (robot, endpoint)
        return h.request_json(self.server.port, "POST", path, body)

    def test_a_robot_is_mapped_on_first_use(self):
        server = h.Server(self.store)
        try:
            listed, ans = robots(server.port)
            h.validate(ans, "robots_response.json")
            self.assertEqual(sorted(listed), sorted(ROBOTS))
            self.assertEqual([r["name"] for r in ans["robots"]], sorted(ROBOTS))
            self.assertEqual([n for n, r in listed.items() if r["default"]], [ans["default_robot"]])
            for name, r in listed.items():
                self.assertTrue(r["ready"], r)
                self.assertEqual(r["mapped"], name == ans["default_robot"], r)  # only the default at start
                self.assertNotIn("reason", r)
            other = next(n for n in sorted(ROBOTS) if n != ans["default_robot"])
            status, _, health = h.request_json(server.port, "GET", "/v1/robots/%s/health" % other)
            self.assertEqual((status, health["ready"], health["mapped"], health["robot"]), (200, True, False, other))
            h.validate(health, "health_response.json")
            self.assertEqual(h.request_json(server.port, "POST", "/v1/robots/%s/fk" % other,
                                            {"config": {"id": 3}})[0], 200)
            listed, _ = robots(server.port)
            self.assertTrue(listed[other]["mapped"])
            self.assertEqual(sum(r["mapped"] for r in listed.values()), 2)
        finally:
            server.stop()

    def test_each_robot_answers_from_its_own_model(self):
        listed, _ = robots(self.server.port)
        for name in ROBOTS:
            with self.subTest(robot=name):
                robot = model(name)
                samples = ref.section_samples(robot, {"samples_per_actuator": 8, "length_min": -0.0392,
                                                      "length_max": 0.0392})
                status, _, info = h.request_json(self.server.port, "GET", "/v1/robots/%s/roadmap" % name)
                self.assertEqual(status, 200)
                h.validate(info, "roadmap_response.json")
                self.assertEqual(info["id"], listed[name]["roadmap"])
                for key in ("L", "r", "sigma", "gamma"):
                    self.assertAlmostEqual(info["robot"][key], robot[key], places=12)
                self.assertEqual(info["robot"]["ellipse"], robot["ellipse"])
                self.assertEqual(info["configurations"], len(samples) ** 3)
                d = info["cube_size"]
                self.assertEqual(d, DISC["cube_size"])
                for config_id in (0, 7, len(samples) ** 3 // 3, len(samples) ** 3 - 1):
                    status, _, fk = self.post(name, "fk", {"config": {"id": config_id}})
                    self.assertEqual(status, 200, fk)
                    mine = ref.lengths_of(config_id, samples)
                    for s in range(3):
                        for j in range(2):
                            self.assertAlmostEqual(fk["lengths"][s][j], mine[s][j], places=12)
                    tip = ref.tip(mine, robot)
                    self.assertLess(math.dist(fk["tip"], tip), 1e-9, (config_id, fk["tip"], tip))
                    self.assertEqual(fk["cube"], ref.cube_of(tip, d))
                self.check_plans(name, robot, samples, d)

    def check_plans(self, name, robot, samples, d):
        """A plan around a sphere: the exact answer's waypoints are the roadmap samples they name, each tip in
        its cube of the cube path; exact and default answers clear of the sphere along their whole motion."""
        n = len(samples) ** 3
        start_id = n // 5
        start_tip = ref.tip(ref.lengths_of(start_id, samples), robot)
        for goal_id in range(n // 2, n, max(1, n // 40)):
            goal = ref.tip(ref.lengths_of(goal_id, samples), robot)
            if math.dist(goal, start_tip) < 0.2:
                continue
            mid = [(a + b) / 2 for a, b in zip(start_tip, goal)]
            sphere = {"center": [mid[0], mid[1], mid[2] + 0.04], "radius": 0.03}
            req = {"start": {"id": start_id}, "goal": {"point": goal},
                   "obstacles": [dict(sphere, type="sphere")], "options": {"refine": "none"}}
            status, _, exact = self.post(name, "plan", req)
            self.assertEqual(status, 200, exact)
            if exact["status"] == "ok":
                break
        else:
            self.fail("no solvable plan found for robot " + name)
        h.validate(exact, "plan_response.json")
        self.assertEqual(exact["cube_path"][-1], ref.cube_of(goal, d))
        self.assertEqual(len(exact["waypoints"]), len(exact["cube_path"]))
        for w, cube in zip(exact["waypoints"], exact["cube_path"]):
            for s, (l1, l2) in enumerate(ref.lengths_of(w["id"], samples)):
                self.assertAlmostEqual(w["lengths"][s][0], l1, places=12)
                self.assertAlmostEqual(w["lengths"][s][1], l2, places=12)
            self.assertEqual(ref.cube_of(ref.tip(w["lengths"], robot), d), cube)
        paths = {"none": [w["lengths"] for w in exact["waypoints"]]}
        del req["options"]
        status, _, auto = self.post(name, "plan", req)
        self.assertEqual((status, auto["status"]), (200, "ok"), auto)
        paths["auto"] = [w["lengths"] for w in auto["waypoints"]]
        self.assertEqual(ref.cube_of(ref.tip(paths["auto"][-1], robot), d), ref.cube_of(goal, d))
        for mode, path in paths.items():
            for s, (l1, l2) in enumerate(ref.lengths_of(start_id, samples)):
                self.assertAlmostEqual(path[0][s][0], l1, places=12)
                self.assertAlmostEqual(path[0][s][1], l2, places=12)
            clearance = ref.min_sphere_clearance(path, robot, sphere["center"], sphere["radius"])
            self.assertGreater(clearance, -1e-6, (name, mode, clearance))

    def test_the_robots_answers_differ(self):
        tips, plans, ids = {}, {}, set()
        req = {"start": {"id": 100}, "goal": {"point": [0.1, 0.1, 0.25]}, "options": {"refine": "none"}}
        for name in ROBOTS:
            tips[name] = self.post(name, "fk", {"config": {"id": 100}})[2]["tip"]
            plans[name] = self.post(name, "plan", req)[2]
            ids.add(plans[name].get("roadmap"))
        self.assertEqual(len(ids), 3)
        names = sorted(ROBOTS)
        for i, a in enumerate(names):
            for b in names[i + 1:]:
                self.assertGreater(math.dist(tips[a], tips[b]), 1e-3, (a, b))
                self.assertNotEqual(plans[a].get("waypoints"), plans[b].get("waypoints"), (a, b))

    def test_unprefixed_routes_serve_the_default_robot(self):
        _, ans = robots(self.server.port)
        default = ans["default_robot"]
        for path in ("/v1/roadmap",):
            plain = h.request(self.server.port, "GET", path)
            prefixed = h.request(self.server.port, "GET", "/v1/robots/%s%s" % (default, path[3:]))
            self.assertEqual((plain[0], plain[2]), (prefixed[0], prefixed[2]))
        req = {"start": {"id": 100}, "goal": {"point": [0.1, 0.1, 0.25]}}
        plain = h.without_times(self.post(None, "plan", req)[2])
        prefixed = h.without_times(self.post(default, "plan", req)[2])
        self.assertEqual(plain, prefixed)
        status, _, health = h.request_json(self.server.port, "GET", "/v1/health")
        self.assertEqual(status, 200)
        self.assertEqual(set(health), {"ready", "status", "roadmap", "fingerprint", "in_flight", "queued", "uptime_s"})

    def test_unknown_robots_are_404_named_only_when_they_are_names(self):
        for method, endpoint, body in (("POST", "plan", {"start": {"id": 1}, "goal": {"id": 2}}),
                                       ("GET", "roadmap", None), ("GET", "health", None),
                                       ("POST", "plan/batch", {"queries": [{"start": {"id": 1}, "goal": {"id": 2}}]})):
            status, _, ans = h.request_json(self.server.port, method, "/v1/robots/zulu/" + endpoint, body)
            self.assertEqual((status, ans["error"]["code"]), (404, "robot_not_found"), endpoint)
            self.assertIn("zulu", ans["error"]["message"])
            h.validate(ans, "error_response.json")
        for bad in ("Zulu", "%3Cb%3Ehi", "-zulu", "z" * 65, "caf%C3%A9"):
            status, _, ans = h.request_json(self.server.port, "POST", "/v1/robots/%s/fk" % bad, {"config": {"id": 1}})
            self.assertEqual((status, ans["error"]["code"]), (404, "robot_not_found"), bad)
            for echoed in ("Zulu", "<b>", "zulu", "z" * 65, "caf"):
                self.assertNotIn(echoed, ans["error"]["message"])
        self.assertEqual(h.request_json(self.server.port, "GET", "/v1/robots/alpha/metrics")[0], 404)
        out = subprocess.run([h.QUERY, "--data", self.store, "--robot", "zulu", "--endpoint", "roadmap"],
                             capture_output=True, text=True)
        self.assertEqual((out.returncode, json.loads(out.stdout)["error"]["code"]), (1, "robot_not_found"))

    def test_query_tool_answers_for_a_named_robot(self):
        for name in ROBOTS:
            out = subprocess.run([h.QUERY, "--data", self.store, "--robot", name, "--endpoint", "fk", "--no-verify"],
                                 input=json.dumps({"config": {"id": 9}}), capture_output=True, text=True)
            self.assertEqual(out.returncode, 0, out.stderr)
            self.assertEqual(json.loads(out.stdout), self.post(name, "fk", {"config": {"id": 9}})[2])

    def test_the_python_client_takes_a_robot(self):
        import sys
        sys.path.insert(0, CLIENT_SRC)
        import roadmap_client as rc
        client = rc.RoadmapClient("http://127.0.0.1:%d" % self.server.port, retries=0)
        listed = client.robots()
        self.assertEqual([r.name for r in listed], sorted(ROBOTS))
        raw = {r["name"]: r for r in robots(self.server.port)[1]["robots"]}
        for r in listed:
            self.assertEqual((r.roadmap, r.fingerprint, r.ready, r.default), (raw[r.name]["roadmap"],
                             raw[r.name]["fingerprint"], raw[r.name]["ready"], raw[r.name]["default"]))
        bravo = rc.RoadmapClient("http://127.0.0.1:%d" % self.server.port, robot="bravo")
        self.assertEqual(bravo.roadmap().robot["L"], 0.12)
        self.assertEqual(client.for_robot("charlie").roadmap().robot["L"], 0.18)
        self.assertEqual(client.roadmap(robot="alpha").id, raw["alpha"]["roadmap"])
        self.assertEqual(client.roadmap().id, raw[robots(self.server.port)[1]["default_robot"]]["roadmap"])
        fk = bravo.fk(rc.ConfigId(11))
        self.assertEqual(fk.raw, self.post("bravo", "fk", {"config": {"id": 11}})[2])
        self.assertEqual(bravo.fk(rc.ConfigId(11), robot="charlie").raw, self.post("charlie", "fk", {"config": {"id": 11}})[2])
        plan = bravo.plan(rc.PlanRequest(rc.ConfigId(123), rc.Point(0.1, 0.1, 0.2)))
        self.assertEqual(plan.raw["roadmap"], raw["bravo"]["roadmap"])
        self.assertEqual(bravo.health().raw["robot"], "bravo")
        with self.assertRaises(rc.ApiError) as e:
            client.fk(rc.ConfigId(1), robot="zulu")
        self.assertEqual((e.exception.code, e.exception.http_status), ("robot_not_found", 404))
        for bad in ("Bravo", "", "a/b", "x" * 65):
            with self.assertRaises(rc.InvalidRequest) as e:
                client.fk(rc.ConfigId(1), robot=bad)
            self.assertEqual(e.exception.field, "robot")
        with self.assertRaises(rc.InvalidRequest):
            rc.RoadmapClient(robot="../v1")

    def test_metrics_are_labelled_by_robot(self):
        def count(text, robot):
            m = re.search(r'^roadmap_robot_requests_total\{robot="%s",route="/v1/fk",status="200"\} (\d+)$' % robot,
                          text, re.M)
            return int(m.group(1)) if m else 0
        before = h.request(self.server.port, "GET", "/metrics")[2].decode()
        for _ in range(3):
            self.post("bravo", "fk", {"config": {"id": 5}})
        self.post("charlie", "fk", {"config": {"id": 5}})
        self.post("zulu", "fk", {"config": {"id": 5}})
        after = h.request(self.server.port, "GET", "/metrics")[2].decode()
        self.assertEqual(count(after, "bravo") - count(before, "bravo"), 3)
        self.assertEqual(count(after, "charlie") - count(before, "charlie"), 1)
        self.assertNotIn('robot="zulu"', after)
        self.assertIn('roadmap_robot_mapped{robot="bravo"} 1', after)
        self.assertIn('roadmap_robot_ready{robot="charlie"} 1', after)


class DamagedRobotTest(unittest.TestCase):
    def test_a_damaged_robot_is_unready_while_the_others_answer_and_a_rebuild_mends_it(self):
        root, folder, store, server = serve_fleet("fleet-damaged")
        try:
            listed, _ = robots(server.port)
            shard = robot_shards(store, listed["charlie"]["roadmap"])[0]
            with open(shard, "r+b") as f:  # one byte near its end: the checksum at mapping no longer matches
                f.seek(os.path.getsize(shard) - 3)
                byte = f.read(1)
                f.seek(-1, os.SEEK_CUR)
                f.write(bytes([byte[0] ^ 0xFF]))
            status, _, ans = h.request_json(server.port, "POST", "/v1/robots/charlie/plan",
                                            {"start": {"id": 1}, "goal": {"id": 2}})
            self.assertEqual((status, ans["error"]["code"]), (503, "robot_unready"), ans)
            self.assertIn("charlie", ans["error"]["message"])
            self.assertIn(os.path.basename(shard), ans["error"]["message"])
            self.assertNotIn(root, ans["error"]["message"])  # the server's own paths stay its own
            listed, ans = robots(server.port)
            h.validate(ans, "robots_response.json")
            self.assertFalse(listed["charlie"]["ready"])
            self.assertIn(os.path.basename(shard), listed["charlie"]["reason"])
            self.assertNotIn(root, listed["charlie"]["reason"])
            status, _, health = h.request_json(server.port, "GET", "/v1/robots/charlie/health")
            self.assertEqual((status, health["status"], health["ready"]), (503, "unready", False))
            h.validate(health, "health_response.json")
            for name in ("alpha", "bravo"):
                status, _, plan = h.request_json(server.port, "POST", "/v1/robots/%s/plan" % name,
                                                 {"start": {"id": 1}, "goal": {"id": 200}})
                self.assertEqual((status, plan["status"]), (200, "ok"), (name, plan))
                self.assertTrue(listed[name]["ready"])
            self.assertEqual(h.request_json(server.port, "GET", "/v1/health")[0], 200)
            new_id = rebuild(store, folder, "charlie")  # a new version; SIGHUP retries the unready robot
            server.signal(signal.SIGHUP)
            deadline = time.time() + 30
            while time.time() < deadline and not robots(server.port)[0]["charlie"]["mapped"]:
                time.sleep(0.05)
            listed, _ = robots(server.port)
            self.assertEqual((listed["charlie"]["roadmap"], listed["charlie"]["ready"]), (new_id, True))
            status, _, plan = h.request_json(server.port, "POST", "/v1/robots/charlie/plan",
                                             {"start": {"id": 1}, "goal": {"id": 200}})
            self.assertEqual((status, plan["status"], plan["roadmap"]), (200, "ok", new_id))
        finally:
            self.assertEqual(server.stop(), 0)


class StoreFilesTest(unittest.TestCase):
    """Health looks at the files of each robot's roadmap (stat only, at most once a second per robot)."""

    def wait_health(self, port, name, done, timeout=10):
        deadline = time.time() + timeout
        while True:
            status, _, health = h.request_json(port, "GET", "/v1/robots/%s/health" % name)
            if done(status, health) or time.time() > deadline:
                h.validate(health, "health_response.json")
                return status, health

    def test_health_tells_of_files_gone_from_the_store_naming_them_relative_to_it(self):
        root, folder, store, server = serve_fleet("fleet-files")
        try:
            listed, _ = robots(server.port)
            self.assertTrue(all(r["ready"] for r in listed.values()), listed)
            # Unmapped: its files deleted, it is unready at once, not at its first plan.
            bravo = listed["bravo"]["roadmap"]
            self.assertFalse(listed["bravo"]["mapped"])
            shards = robot_shards(store, bravo)
            for path in shards:
                os.remove(path)
            status, health = self.wait_health(server.port, "bravo", lambda st, _: st == 503)
            self.assertEqual((status, health["status"]), (503, "unready"), health)
            relative = os.path.relpath(shards[0], store)
            self.assertIn("roadmap %s: its file %s is missing from the store" % (bravo, relative), health["reason"])
            self.assertNotIn(root, health["reason"])
            listed, ans = robots(server.port)
            h.validate(ans, "robots_response.json")
            self.assertEqual((listed["bravo"]["ready"], listed["bravo"]["reason"]), (False, health["reason"]))
            status, _, ans = h.request_json(server.port, "POST", "/v1/robots/bravo/plan", {"start": {"id": 1}, "goal": {"id": 2}})
            self.assertEqual((status, ans["error"]["code"]), (503, "robot_unready"), ans)
            self.assertNotIn(root, ans["error"]["message"])

            # Mapped (the default robot): its pages stay valid after the unlink, so it answers, with a warning.
            alpha = listed["alpha"]["roadmap"]
            self.assertTrue(listed["alpha"]["mapped"])
            shard = robot_shards(store, alpha)[0]
            os.remove(shard)
            status, health = self.wait_health(server.port, "alpha", lambda _, hl: "warning" in hl)
            self.assertEqual((status, health["ready"]), (200, True), health)
            self.assertIn("its file %s is missing" % os.path.relpath(shard, store), health["warning"])
            self.assertNotIn(root, health["warning"])
            status, _, plan = h.request_json(server.port, "POST", "/v1/plan", {"start": {"id": 1}, "goal": {"id": 200}})
            self.assertEqual((status, plan["status"]), (200, "ok"), plan)
            status, _, top = h.request_json(server.port, "GET", "/v1/health")
            self.assertEqual((status, top["warning"]), (200, health["warning"]))

            # Mapped, its file replaced by one of another size: the store no longer matches its catalog.
            status, _, plan = h.request_json(server.port, "POST", "/v1/robots/charlie/plan", {"start": {"id": 1}, "goal": {"id": 200}})
            self.assertEqual(status, 200, plan)
            shard = robot_shards(store, listed["charlie"]["roadmap"])[0]
            size = os.path.getsize(shard)
            with open(shard + ".new", "wb") as f:
                f.write(b"\0" * 100)
            os.replace(shard + ".new", shard)
            status, health = self.wait_health(server.port, "charlie", lambda st, _: st == 503)
            self.assertEqual((status, health["status"], health["mapped"]), (503, "unready", True), health)
            self.assertIn("its file %s is 100 bytes, the catalog records %d" % (os.path.relpath(shard, store), size),
                          health["reason"])
        finally:
            self.assertEqual(server.stop(), 0)


class ReloadUnderLoadTest(unittest.TestCase):
    def test_a_rebuilt_robot_is_picked_up_by_sighup_under_load_without_a_failed_request(self):
        root, folder, store, server = serve_fleet("fleet-reload", "--max-in-flight", "64")
        try:
            before, ans = robots(server.port)
            results, stop = [], threading.Event()
            req = {"start": {"id": 123}, "goal": {"id": 345}}

            def client(k):
                robot = ("alpha", "bravo", "charlie", None)[k % 4]
                path = "/v1/plan" if robot is None else "/v1/robots/%s/plan" % robot
                while not stop.is_set():
                    status, _, a = h.request_json(server.port, "POST", path, req)
                    results.append((robot or ans["default_robot"], status, a.get("status"), a.get("roadmap")))

            threads = [threading.Thread(target=client, args=(k,)) for k in range(8)]
            for t in threads:
                t.start()
            h.wait_for("answers before the reload", lambda: len(results) >= 8, 60)
            new_id = rebuild(store, folder, "bravo")
            self.assertNotEqual(new_id, before["bravo"]["roadmap"])
            server.signal(signal.SIGHUP)
            h.wait_for("bravo's new roadmap", lambda: robots(server.port)[0]["bravo"]["roadmap"] == new_id, 30)
            answered = len(results)
            h.wait_for("answers after the reload", lambda: len(results) >= answered + 8, 60)
            stop.set()
            for t in threads:
                t.join()
            self.assertGreater(len(results), 20)
            self.assertEqual([r for r in results if r[1] != 200 or r[2] != "ok"], [])
            served = {}
            for robot, _, _, roadmap in results:
                served.setdefault(robot, set()).add(roadmap)
            self.assertEqual(served["bravo"], {before["bravo"]["roadmap"], new_id})
            for name in ("alpha", "charlie"):
                self.assertEqual(served[name], {before[name]["roadmap"]})
            self.assertIn("robot bravo: switched from roadmap %s to %s" % (before["bravo"]["roadmap"], new_id),
                          server.log_text())
        finally:
            self.assertEqual(server.stop(), 0)


class StoreBeforeNamedRobotsTest(unittest.TestCase):
    """tests/fixtures/catalog-v2-store: written by the builder before named robots; served read-only."""

    FIXTURE = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "fixtures", "catalog-v2-store")

    def test_its_unprefixed_routes_answer_as_a_one_robot_server(self):
        store = os.path.join(h.fresh_dir("fleet-v2"), "store")
        shutil.copytree(self.FIXTURE, store)
        server = h.Server(store, log_dir=os.path.dirname(store))
        try:
            listed, ans = robots(server.port)
            self.assertEqual((list(listed), ans["default_robot"]), (["default"], "default"))
            status, _, info = h.request_json(server.port, "GET", "/v1/roadmap")
            self.assertEqual(status, 200)
            self.assertEqual(info["id"], listed["default"]["roadmap"])
            self.assertEqual(info["robot"]["L"], 0.13)  # the newer of its two roadmaps
            status, _, health = h.request_json(server.port, "GET", "/v1/health")
            self.assertEqual((status, health["roadmap"]), (200, info["id"]))
            self.assertEqual(set(health), {"ready", "status", "roadmap", "fingerprint", "in_flight", "queued", "uptime_s"})
            robot = dict(model("alpha"), L=0.13)
            samples = ref.section_samples(robot, {"samples_per_actuator": 4, "length_min": -0.0392, "length_max": 0.0392})
            self.assertEqual(info["configurations"], len(samples) ** 3)
            for config_id in (0, 77, len(samples) ** 3 - 1):
                status, _, fk = h.request_json(server.port, "POST", "/v1/fk", {"config": {"id": config_id}})
                self.assertLess(math.dist(fk["tip"], ref.tip(ref.lengths_of(config_id, samples), robot)), 1e-9)
            for body in ({"start": {"id": 3}, "goal": {"id": 500}}, {"start": {"id": 3}, "goal": {"id": 500},
                                                                      "options": {"refine": "none"}}):
                status, _, plain = h.request_json(server.port, "POST", "/v1/plan", body)
                self.assertEqual(status, 200)
                code, tool = h.query_cli(store, "plan", body)
                self.assertEqual((code, h.without_times(tool)), (0, h.without_times(plain)))
                prefixed = h.request_json(server.port, "POST", "/v1/robots/default/plan", body)[2]
                self.assertEqual(h.without_times(prefixed), h.without_times(plain))
        finally:
            self.assertEqual(server.stop(), 0)


if __name__ == "__main__":
    unittest.main(verbosity=2)
