#!/usr/bin/env python3
"""deploy/k8s/, docker/stack.yaml and docker/compose.yaml against what the image and the server really offer:
the port and health path served, the signal the server drains on, stop grace periods at least the drain time,
read-only store mounts, the indexed build job, and selectors that select. No engine needed (plain YAML).
  python3 -m unittest -v test_manifests   (from tests/container)
"""
import glob
import os
import re
import unittest

import yaml

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
K8S = os.path.join(ROOT, "deploy", "k8s")


def text(*path):
    with open(os.path.join(ROOT, *path)) as f:
        return f.read()


def with_defaults(compose_text):
    """A stack or compose file with every ${VAR:-default} replaced by its default, as deployed without the variable."""
    return re.sub(r"\$\{[A-Z_]+:-([^}]*)\}", r"\1", compose_text).replace("$$", "$")


def serve_default(var):
    m = re.search(r'^%s="\$\{%s:-(\d+)\}"' % (var, var), text("scripts", "serve.sh"), re.M)
    return int(m.group(1))


def drain_seconds(env):
    """The longest a stop may take (scripts/serve.sh): nginx finishes its requests, bounded by its read timeout."""
    get = lambda v: int(env.get(v, serve_default(v)))
    queue, deadline = get("QUEUE_TIMEOUT_MS"), get("MAX_TIMEOUT_MS")
    batch = int(env.get("MAX_BATCH_MS", deadline))
    return max(queue + deadline, batch) // 1000 + 10


def seconds(duration):
    m = re.fullmatch(r"(\d+)(s|m)", str(duration))
    return int(m.group(1)) * (60 if m.group(2) == "m" else 1)


def image_port():
    return int(re.search(r"^ENV .*\bPORT=(\d+)", text("docker", "Dockerfile"), re.M).group(1))


def fleet_size():
    return len(glob.glob(os.path.join(ROOT, "deploy", "fleet", "*.json")))


class ServerFacts(unittest.TestCase):
    """What the manifests are checked against, read from the sources themselves."""

    def test_health_route_and_drain_signal_exist(self):
        self.assertIn('{"/v1/health", Method::Get', text("server", "routes.cpp"))
        self.assertIn("| `GET /v1/health` |", text("docs", "http.md"))
        main = text("server", "main.cpp")
        self.assertIn("sigaddset(&signals, SIGTERM)", main)
        self.assertIn("server.stop()", main)
        self.assertRegex(text("scripts", "serve.sh"), r"trap stop TERM")
        self.assertIn("STOPSIGNAL SIGTERM", text("docker", "Dockerfile"))


class Kubernetes(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.docs = {}
        for path in sorted(glob.glob(os.path.join(K8S, "*.yaml"))):
            with open(path) as f:
                for doc in yaml.safe_load_all(f):
                    cls.docs[(doc["kind"], doc["metadata"]["name"])] = doc
        cls.deployment = cls.docs[("Deployment", "roadmap-server")]
        cls.pod = cls.deployment["spec"]["template"]["spec"]
        cls.server = cls.pod["containers"][0]
        cls.env = {e["name"]: e["value"] for e in cls.server.get("env", []) if "value" in e}

    def test_every_manifest_has_what_its_kind_needs(self):
        kinds = sorted(k for k, _ in self.docs)
        self.assertEqual(kinds, ["Deployment", "Job", "PersistentVolume", "PersistentVolume",
                                 "PersistentVolumeClaim", "PersistentVolumeClaim", "PodDisruptionBudget", "Service"])
        for (kind, name), doc in self.docs.items():
            self.assertIn("apiVersion", doc, name)
            self.assertIn("spec", doc, name)

    def test_the_port_served_is_the_port_declared_and_probed(self):
        port = int(self.env.get("PORT", image_port()))
        self.assertEqual(self.env.get("HOST", "0.0.0.0"), "0.0.0.0")  # serve.sh's nginx must face the pod network
        ports = {p["name"]: p["containerPort"] for p in self.server["ports"]}
        self.assertEqual(ports, {"http": port})
        for probe in ("startupProbe", "readinessProbe", "livenessProbe"):
            get = self.server[probe]["httpGet"]
            self.assertEqual(get["path"], "/v1/health", probe)
            self.assertIn(get["port"], ("http", port), probe)
        service = self.docs[("Service", "roadmap-server")]
        target = service["spec"]["ports"][0]["targetPort"]
        self.assertIn(target, ("http", port))

    def test_grace_period_covers_the_drain_and_the_pre_stop(self):
        pre_stop = self.server["lifecycle"]["preStop"]["exec"]["command"]
        self.assertEqual(pre_stop[0], "sleep")
        self.assertGreaterEqual(self.pod["terminationGracePeriodSeconds"], drain_seconds(self.env) + int(pre_stop[1]))

    def test_the_store_is_mounted_read_only_from_a_read_only_many_claim(self):
        mounts = {m["mountPath"]: m for m in self.server["volumeMounts"]}
        store = mounts["/data"]
        self.assertTrue(store.get("readOnly"))
        volume = [v for v in self.pod["volumes"] if v["name"] == store["name"]][0]
        claim = volume["persistentVolumeClaim"]
        self.assertTrue(claim.get("readOnly"))
        self.assertEqual(self.docs[("PersistentVolumeClaim", claim["claimName"])]["spec"]["accessModes"],
                         ["ReadOnlyMany"])
        self.assertTrue(self.server["securityContext"]["readOnlyRootFilesystem"])
        self.assertIn("/tmp", mounts)  # serve.sh's run directory (RUN_DIR) must be writable
        self.assertTrue(self.env["RUN_DIR"].startswith("/tmp/"))

    def test_resources_match_the_server_threads(self):
        requests = self.server["resources"]["requests"]
        self.assertEqual(int(requests["cpu"]), int(self.env["THREADS"]))
        self.assertEqual(self.env["THREADS"], self.env["MAX_IN_FLIGHT"])  # one computing query per core
        gib = float(requests["memory"].rstrip("Gi"))
        self.assertGreaterEqual(gib * 2 ** 30, 1.3e9)  # at least the full store's pages (README: 1.3 GB)
        self.assertTrue(self.pod["securityContext"]["runAsNonRoot"])
        self.assertNotEqual(self.pod["securityContext"]["runAsUser"], 0)

    def test_rolling_update_keeps_every_replica_until_its_successor_is_ready(self):
        self.assertEqual(self.deployment["spec"]["strategy"]["rollingUpdate"]["maxUnavailable"], 0)
        self.assertGreaterEqual(self.deployment["spec"]["replicas"], 2)

    def test_selectors_select_the_server_pods(self):
        labels = self.deployment["spec"]["template"]["metadata"]["labels"]
        for selector in (self.deployment["spec"]["selector"]["matchLabels"],
                         self.docs[("Service", "roadmap-server")]["spec"]["selector"],
                         self.docs[("PodDisruptionBudget", "roadmap-server")]["spec"]["selector"]["matchLabels"]):
            self.assertTrue(selector and all(labels.get(k) == v for k, v in selector.items()), selector)
        self.assertLess(self.docs[("PodDisruptionBudget", "roadmap-server")]["spec"]["minAvailable"],
                        self.deployment["spec"]["replicas"])

    def test_the_fleet_job_has_one_index_per_description(self):
        job = self.docs[("Job", "roadmap-fleet-build")]["spec"]
        self.assertEqual(job["completionMode"], "Indexed")
        self.assertEqual(job["completions"], fleet_size())
        container = job["template"]["spec"]["containers"][0]
        self.assertEqual(container["command"], ["/opt/roadmap/docker/build-fleet.sh"])
        self.assertIn("build-fleet.sh", text("docker", "stage.sh"))
        slot = [e for e in container["env"] if e["name"] == "SLOT"][0]
        self.assertEqual(slot["valueFrom"]["fieldRef"]["fieldPath"],
                         "metadata.annotations['batch.kubernetes.io/job-completion-index']")
        claim = job["template"]["spec"]["volumes"][0]["persistentVolumeClaim"]["claimName"]
        self.assertIn("ReadWriteMany", self.docs[("PersistentVolumeClaim", claim)]["spec"]["accessModes"])


class SwarmStack(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.stack = yaml.safe_load(with_defaults(text("docker", "stack.yaml")))
        cls.services = cls.stack["services"]
        cls.server = cls.services["server"]

    def test_server_replicas_are_found_by_dns_and_health_gated(self):
        deploy = self.server["deploy"]
        self.assertEqual(deploy["endpoint_mode"], "dnsrr")
        self.assertGreaterEqual(int(deploy["replicas"]), 2)
        self.assertEqual(deploy["update_config"]["order"], "start-first")
        self.assertIn(deploy["update_config"]["failure_action"], ("rollback", "pause"))
        self.assertEqual(self.server["healthcheck"]["test"], ["CMD", "/opt/roadmap/docker/healthcheck.sh"])
        check = text("docker", "healthcheck.sh")
        self.assertIn("GET /v1/health", check)
        self.assertIn('"ready":true', check)
        self.assertIn("${PORT:-%d}" % image_port(), check)

    def test_grace_period_covers_the_drain(self):
        self.assertEqual(self.server["stop_signal"], "SIGTERM")
        env = {k: str(v) for k, v in self.server.get("environment", {}).items()}
        self.assertGreaterEqual(seconds(self.server["stop_grace_period"]), drain_seconds(env))
        edge = self.services["edge"]
        self.assertEqual(edge["stop_signal"], "SIGQUIT")  # nginx's graceful stop
        self.assertGreaterEqual(seconds(edge["stop_grace_period"]), drain_seconds({}))

    def test_the_store_is_read_only_for_servers_and_writable_for_builds(self):
        (mount,) = self.server["volumes"]
        self.assertEqual((mount["target"], mount["read_only"]), ("/data", True))
        for job in ("build", "fleet"):
            self.assertEqual(self.services[job]["deploy"]["mode"], "replicated-job")
            self.assertFalse(self.services[job]["volumes"][0].get("read_only", False))
        self.assertEqual(self.services["build"]["volumes"][0]["source"], mount["source"])

    def test_the_fleet_job_has_one_task_per_description(self):
        fleet = self.services["fleet"]
        self.assertEqual(int(fleet["deploy"]["replicas"]), fleet_size())
        self.assertEqual(fleet["environment"]["SLOT"], "{{.Task.Slot}}")
        self.assertEqual(fleet["entrypoint"], ["/opt/roadmap/docker/build-fleet.sh"])

    def test_the_edge_is_published_on_its_node_and_reaches_every_replica(self):
        edge = self.services["edge"]
        (port,) = edge["ports"]
        self.assertEqual(port["mode"], "host")
        conf = text("docker", "edge.conf")
        self.assertIn("resolver 127.0.0.11", conf)
        self.assertRegex(conf, r"set \$replicas tasks\.server;")
        self.assertIn("proxy_pass http://$replicas:%d;" % image_port(), conf)
        self.assertRegex(conf, r"listen %d;" % port["target"])
        # nginx's read timeout towards a replica: at least the replica's own.
        read = int(re.search(r"proxy_read_timeout (\d+)s", conf).group(1))
        self.assertGreaterEqual(read, drain_seconds({}))


class Compose(unittest.TestCase):
    def test_compose_serves_the_image_port_read_only_with_the_drain_grace(self):
        compose = yaml.safe_load(with_defaults(text("docker", "compose.yaml")))
        server = compose["services"]["server"]
        self.assertTrue(server["volumes"][0].endswith(":/data:ro"))
        self.assertEqual(server["ports"], ["%d:%d" % (image_port(), image_port())])
        self.assertEqual(server["stop_signal"], "SIGTERM")
        env = {k: str(v) for k, v in server.get("environment", {}).items()}
        self.assertGreaterEqual(seconds(server["stop_grace_period"]), drain_seconds(env))

    def test_the_access_override_hands_serve_sh_its_mounted_secret(self):
        auth = yaml.safe_load(text("docker", "compose.auth.yaml"))
        server = auth["services"]["server"]
        (secret,) = server["secrets"]
        self.assertIn(secret, auth["secrets"])
        self.assertEqual(server["environment"]["AUTH_TOKENS"], "/run/secrets/" + secret)  # compose's mount point
        self.assertRegex(text("scripts", "serve.sh"), r'--auth-tokens "\$AUTH_TOKENS"')


if __name__ == "__main__":
    unittest.main()
