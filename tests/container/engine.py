"""The Docker engine for the container test: found or started, a one-node swarm, and everything undone after.

Skip: raises Unavailable with the reason when no engine can run here (no dockerd, not root, no overlay2...).
"""
import json
import os
import shutil
import subprocess
import time


class Unavailable(Exception):
    pass


def docker(*args, check=True, timeout=300, input=None):
    out = subprocess.run(["docker"] + list(args), capture_output=True, text=True, timeout=timeout, input=input)
    if check and out.returncode != 0:
        raise RuntimeError("docker %s: %s" % (" ".join(args), (out.stderr or out.stdout).strip()[-2000:]))
    return out.stdout.strip()


def engine_answers():
    try:
        return subprocess.run(["docker", "info", "--format", "{{.ServerVersion}}"], capture_output=True,
                              timeout=20).returncode == 0
    except (OSError, subprocess.TimeoutExpired):
        return False


class Engine:
    """Uses the running engine, or starts dockerd (root only) and stops it again in close()."""

    def __init__(self, scratch):
        self.dockerd = None
        self.left_swarm = False
        if not shutil.which("docker"):
            raise Unavailable("no docker client (scripts/install-deps.sh installs docker.io)")
        client = subprocess.run(["docker", "version", "--format", "{{.Client.Version}}"], capture_output=True,
                                text=True).stdout.strip() or "unknown"
        if not client[:2].isdigit() or int(client.split(".")[0]) < 23:
            # docker stack deploy of older clients (Debian 12's docker.io: 20.10) refuses mode: replicated-job
            raise Unavailable("the docker client %s cannot deploy stack jobs (replicated-job)" % client)
        if not engine_answers():
            self._start_dockerd(scratch)
        state = docker("info", "--format", "{{.Swarm.LocalNodeState}}")
        self.owns_swarm = state != "active"
        if self.owns_swarm:
            out = subprocess.run(["docker", "swarm", "init"], capture_output=True,
                                 text=True, timeout=60)
            if out.returncode != 0:
                self.close()
                raise Unavailable("docker swarm init failed: " + out.stderr.strip()[-500:])

    def _start_dockerd(self, scratch):
        dockerd = shutil.which("dockerd") or ("/usr/sbin/dockerd" if os.path.exists("/usr/sbin/dockerd") else None)
        if not dockerd:
            raise Unavailable("no docker engine answers and there is no dockerd to start")
        if os.geteuid() != 0:
            raise Unavailable("no docker engine answers and dockerd needs root")
        log = open(os.path.join(scratch, "dockerd.log"), "w")
        self.dockerd = subprocess.Popen([dockerd, "--storage-driver", "overlay2"], stdout=log, stderr=log)
        deadline = time.time() + 60
        while time.time() < deadline:
            if self.dockerd.poll() is not None:
                with open(log.name) as f:
                    tail = f.read()[-800:]
                self.dockerd = None
                raise Unavailable("dockerd exited at start: " + tail)
            if engine_answers():
                return
            time.sleep(0.5)
        self.close()
        raise Unavailable("dockerd did not answer within 60 s")

    def close(self):
        if getattr(self, "owns_swarm", False) and not self.left_swarm:
            docker("swarm", "leave", "--force", check=False, timeout=120)
            self.left_swarm = True
        if self.dockerd is not None:
            self.dockerd.terminate()
            try:
                self.dockerd.wait(60)
            except subprocess.TimeoutExpired:
                self.dockerd.kill()
                self.dockerd.wait()
            self.dockerd = None


class Stack:
    """`docker stack deploy` of one file under a name; close() removes its services, containers and volumes."""

    def __init__(self, name, compose_file, env):
        self.name = name
        self.env = env
        out = subprocess.run(["docker", "stack", "deploy", "--resolve-image", "never", "-c", compose_file, name],
                             capture_output=True, text=True, env=dict(os.environ, **env), timeout=120)
        if out.returncode != 0:
            raise RuntimeError("stack deploy: " + out.stderr.strip())

    def service(self, short):
        return "%s_%s" % (self.name, short)

    def tasks(self, short):
        """Tasks of a service that should be running, as dicts with the container id when it has one."""
        ids = docker("service", "ps", "-q", "--filter", "desired-state=running", self.service(short)).split()
        if not ids:
            return []
        return [json.loads(line) for line in docker("inspect", "--format", "{{json .}}", *ids).splitlines()]

    def running_containers(self, short):
        out = []
        for t in self.tasks(short):
            status = t.get("Status", {})
            cid = status.get("ContainerStatus", {}).get("ContainerID")
            if status.get("State") == "running" and cid:
                out.append(cid)
        return out

    def job_done(self, short):
        """(completed tasks, wanted), for a replicated job."""
        info = json.loads(docker("service", "inspect", self.service(short)))[0]
        wanted = info["Spec"]["Mode"]["ReplicatedJob"].get("TotalCompletions", 1)
        ids = docker("service", "ps", "-q", self.service(short)).split()
        states = [json.loads(l)["Status"]["State"] for l in docker("inspect", "--format", "{{json .}}", *ids).splitlines()] if ids else []
        return states.count("complete"), wanted

    def close(self):
        """Services first; then every container of the stack (task history included), its network, its volumes."""
        docker("stack", "rm", self.name, check=False)
        label = "label=com.docker.stack.namespace=%s" % self.name
        deadline = time.time() + 120
        while time.time() < deadline and (docker("ps", "-q", "--filter", label, check=False) or
                                          docker("network", "ls", "-q", "--filter", label, check=False)):
            time.sleep(1)
        for cid in docker("ps", "-aq", "--filter", label, check=False).split():
            docker("rm", "-f", cid, check=False)
        for vol in docker("volume", "ls", "-q", "--filter", label, check=False).split():
            docker("volume", "rm", "-f", vol, check=False)
