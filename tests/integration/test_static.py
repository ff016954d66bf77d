"""The viewer's static files over real HTTP: what is served, with which type, and that nothing else is
(path traversal, dot files, symlinks out of the web directory, other npm packages)."""
import os
import shutil
import subprocess
import unittest

import harness as h

SOURCE_WEB = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))), "web")


class StaticFilesTest(h.ServerTestCase):
    SCRATCH = "static"

    @classmethod
    def server_args(cls):
        # A web directory of our own, with traps: a symlink out of it, a dot file, a second npm package.
        web = cls.web = os.path.join(cls.dir, "web")
        os.makedirs(os.path.join(web, "node_modules", "three", "build"))
        os.makedirs(os.path.join(web, "node_modules", "three", "examples", "jsm", "controls"))
        os.makedirs(os.path.join(web, "node_modules", "other"))
        os.makedirs(os.path.join(web, "sub"))
        files = {"index.html": "<!doctype html><title>t</title>", "app.js": "export const x = 1;",
                 "style.css": "body {}", ".secret.js": "SECRET-CONTENT", "package.json": "{}", "sub/inner.js": "inner",
                 "node_modules/three/build/three.module.js": "three", "node_modules/three/package.json": "{}",
                 "node_modules/three/examples/jsm/controls/OrbitControls.js": "orbit",
                 "node_modules/other/index.js": "other"}
        for name, text in files.items():
            with open(os.path.join(web, name), "w") as f:
                f.write(text)
        with open(os.path.join(cls.dir, "outside.js"), "w") as f:
            f.write("OUTSIDE-CONTENT")
        os.symlink(os.path.join(cls.dir, "outside.js"), os.path.join(web, "escape.js"))
        os.symlink(os.path.join(web, "app.js"), os.path.join(web, "alias.js"))
        return ("--web", web)

    def get(self, path, method="GET"):
        request = "%s %s HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n" % (method, path)
        return h.raw(self.server.port, request.encode())

    def test_serves_the_page_its_modules_and_three(self):
        for path, body, type_ in [("/", b"<!doctype html><title>t</title>", "text/html; charset=utf-8"),
                                  ("/index.html", b"<!doctype html><title>t</title>", "text/html; charset=utf-8"),
                                  ("/app.js", b"export const x = 1;", "text/javascript; charset=utf-8"),
                                  ("/alias.js", b"export const x = 1;", "text/javascript; charset=utf-8"),
                                  ("/style.css", b"body {}", "text/css; charset=utf-8"),
                                  ("/node_modules/three/build/three.module.js", b"three", "text/javascript; charset=utf-8"),
                                  ("/node_modules/three/examples/jsm/controls/OrbitControls.js", b"orbit",
                                   "text/javascript; charset=utf-8"),
                                  ("/app.js?v=2", b"export const x = 1;", "text/javascript; charset=utf-8")]:
            status, headers, data = self.get(path)
            self.assertEqual((status, data, headers.get("content-type")), (200, body, type_), path)
            self.assertEqual(headers.get("x-content-type-options"), "nosniff")

    def test_serves_nothing_else(self):
        for path in ["/../outside.js", "/%2e%2e/outside.js", "/sub/../app.js", "/./app.js", "//app.js",
                     "/escape.js", "/.secret.js", "/package.json", "/sub/inner.js", "/node_modules/other/index.js",
                     "/node_modules/three/package.json", "/node_modules/three/build/../../other/index.js",
                     "/node_modules/three/build/%2e%2e/%2e%2e/other/index.js", "/missing.js", "/app.js/",
                     "/node_modules/three/examples/jsm/controls/", "/web/app.js", "/app.js%00.html"]:
            status, headers, data = self.get(path)
            self.assertEqual(status, 404, path)
            self.assertNotIn(b"OUTSIDE-CONTENT", data)
            self.assertNotIn(b"SECRET-CONTENT", data)

    def test_other_methods_are_refused(self):
        status, headers, _ = h.request(self.server.port, "POST", "/", b"{}")
        self.assertEqual(status, 405)
        self.assertEqual(headers.get("allow"), "GET, HEAD")
        status, headers, _ = h.request(self.server.port, "POST", "/app.js", b"{}")
        self.assertEqual((status, headers.get("allow")), (405, "GET, HEAD"))

    def test_the_api_is_unchanged(self):
        self.assertEqual(self.get("/v1/health")[0], 200)
        self.assertEqual(self.get("/v1/nothing")[0], 404)

    def test_a_missing_web_directory_is_refused_at_start(self):
        out = subprocess.run([h.SERVER, "--data", self.store, "--port", "0", "--web", os.path.join(self.dir, "none")],
                             capture_output=True, text=True, timeout=30)
        self.assertEqual(out.returncode, 2)
        self.assertIn("--web", out.stderr)

    def test_an_installed_binary_finds_the_installed_viewer(self):
        prefix = os.path.join(self.dir, "prefix")
        os.makedirs(os.path.join(prefix, "bin"))
        os.makedirs(os.path.join(prefix, "share", "continuum-roadmap", "web"))
        with open(os.path.join(prefix, "share", "continuum-roadmap", "web", "index.html"), "w") as f:
            f.write("installed viewer")
        shutil.copy(h.SERVER, os.path.join(prefix, "bin", "roadmap-server"))
        server = h.Server(self.store, binary=os.path.join(prefix, "bin", "roadmap-server"))
        try:
            self.assertEqual(h.request(server.port, "GET", "/")[::2], (200, b"installed viewer"))
        finally:
            server.stop()

    def test_the_project_viewer_is_the_default(self):
        server = h.Server(self.store)
        try:
            status, headers, data = h.request(server.port, "GET", "/")
            with open(os.path.join(SOURCE_WEB, "index.html"), "rb") as f:
                self.assertEqual((status, data), (200, f.read()))
            status, _, _ = h.request(server.port, "GET", "/node_modules/three/build/three.module.js")
            self.assertEqual(status, 200)
        finally:
            server.stop()


if __name__ == "__main__":
    unittest.main()
