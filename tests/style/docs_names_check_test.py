"""docs_names_check.py on scratch copies of docs/architecture.md, each with one wrong thing: it fails and names it."""
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
CHECK = os.path.join(HERE, "docs_names_check.py")


def run(*args):
    return subprocess.run([sys.executable, CHECK, "--root", ROOT] + list(args), capture_output=True, text=True)


class DocsNamesCheckTest(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp()
        self.addCleanup(shutil.rmtree, self.dir)
        with open(os.path.join(ROOT, "docs", "architecture.md")) as f:
            self.text = f.read()

    def check_with(self, line):
        path = os.path.join(self.dir, "architecture.md")
        with open(path, "w") as f:
            f.write(self.text + "\n" + line + "\n")
        return run(path)

    def test_the_page_as_it_is_passes(self):
        out = self.check_with("")
        self.assertEqual(out.returncode, 0, out.stdout + out.stderr)

    def test_each_wrong_thing_fails_and_is_named(self):
        for line, named in [("The kernels come from `tile::kernelsForThisCpu`.", "tile::kernelsForThisCpu"),
                            ("The render step is `renderPlanAnswer`.", "renderPlanAnswer"),
                            ("Outer and inner both exist, apart: `Engine::renderPlan`.", "Engine::renderPlan"),
                            ("See `src/plan/pipeline/stages.cpp`.", "src/plan/pipeline/stages.cpp"),
                            ("See `server/openapi/`.", "server/openapi"),
                            ("Run it with `--no-such-flag`.", "--no-such-flag"),
                            ("The [spec](nowhere.md) says so.", "nowhere.md"),
                            ("Data lives in /home/someone/data.", "/home/someone/data"),
                            ("The relaxation went from 2 s to 1 s.", "went from")]:
            out = self.check_with(line)
            self.assertEqual(out.returncode, 1, line + "\n" + out.stdout)
            self.assertIn(named, out.stdout, line)
            self.assertEqual(len([l for l in out.stdout.splitlines() if ": " in l and "miss" not in l]), 1, out.stdout)


if __name__ == "__main__":
    unittest.main()
