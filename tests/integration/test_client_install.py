"""The Python client's install line of the README, run as written in a fresh virtual environment (no
network, no wheel package), then the client imported from that environment."""
import os
import shutil
import subprocess
import unittest

import harness as h

SOURCE = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def readme_install_line():
    with open(os.path.join(SOURCE, "README.md")) as f:
        lines = [l.strip() for l in f if "python3 -m venv" in l and "clients/python" in l]
    assert len(lines) == 1, "README.md should hold one install line of the client, found %r" % lines
    return lines[0].split("#")[0].strip()


class ClientInstallTest(unittest.TestCase):
    def test_readme_install_line_works_in_a_fresh_venv(self):
        work = h.fresh_dir("client-install")
        shutil.copytree(os.path.join(SOURCE, "clients", "python"), os.path.join(work, "clients", "python"),
                        ignore=shutil.ignore_patterns("__pycache__", "*.egg-info", "build"))
        env = {k: v for k, v in os.environ.items() if not k.lower().endswith("_proxy") and not k.startswith("PIP_")}
        env.update(http_proxy="http://127.0.0.1:9", https_proxy="http://127.0.0.1:9")  # any download would fail
        line = readme_install_line()
        run = subprocess.run(["bash", "-c", line], cwd=work, env=env, capture_output=True, text=True, timeout=300)
        self.assertEqual(run.returncode, 0, line + "\n" + run.stdout + run.stderr)
        python = os.path.join(work, "v", "bin", "python")
        probe = ("import importlib.util, roadmap_client\n"
                 "print(roadmap_client.__file__)\n"
                 "print(importlib.util.find_spec('wheel') is None)\n"
                 "print(roadmap_client.RoadmapClient('http://127.0.0.1:1').__class__.__name__)\n")
        out = subprocess.run([python, "-c", probe], cwd="/", env=env, capture_output=True, text=True, timeout=60)
        self.assertEqual(out.returncode, 0, out.stderr)
        where, no_wheel, name = out.stdout.split()
        self.assertTrue(where.startswith(os.path.join(work, "v", "lib")), where)
        self.assertEqual(no_wheel, "True", "the venv should have no wheel package: the test would prove nothing")
        self.assertEqual(name, "RoadmapClient")


if __name__ == "__main__":
    unittest.main()
