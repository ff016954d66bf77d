"""GET /v1/openapi.json against the server: the served document is the built one, every operation it
describes is answered, every route of the server's table is in it, and real answers validate against it."""
import json
import os
import re
import unittest

import jsonschema

import harness as h

SOURCE = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BUILT = os.path.join(h.BIN, "openapi.json")
PLAN = {"start": {"id": 5}, "goal": {"point": [0.1, 0.1, 0.25]}}
SCENE = {"obstacles": [{"type": "sphere", "center": [0.3, 0.3, 0.3], "radius": 0.01}]}
BODIES = {"/fk": {"config": {"id": 5}}, "/plan": PLAN, "/ik": PLAN, "/plan/batch": {"queries": [PLAN]},
          "/reach": {"point": [0.1, 0.1, 0.25]}, "/scenes/{scene}": SCENE}


def server_routes():
    """(path, method) of every row of the route table in server/routes.cpp, expanded as the server serves it."""
    with open(os.path.join(SOURCE, "server", "routes.cpp")) as f:
        rows = re.findall(r'\{"(/[^"]*)", Method::(\w+), Responder::\w+([^}]*)\}', f.read())
    assert len(rows) >= 10, rows
    out = set()
    for path, method, rest in rows:
        flags = [x.strip() for x in rest.split(",")][3:]  # after call and tool_name: per_robot, named_items
        per_robot, named = (flags + ["false", "false"])[:2]
        bases = [path] + (["/v1/robots/{robot}" + path[len("/v1"):]] if per_robot == "true" else [])
        for base in bases:
            out.add((base, method.lower()))
            if named == "true":
                out |= {(base + "/{scene}", m) for m in ("get", "put", "delete")}
    return out


class OpenApiTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = h.fresh_dir("openapi")
        cls.store = os.path.join(cls.dir, "store")
        h.build_roadmap(cls.store)
        web = os.path.join(cls.dir, "web")
        os.makedirs(web)
        with open(os.path.join(web, "index.html"), "w") as f:
            f.write("<!doctype html><title>viewer</title>")
        cls.server = h.Server(cls.store, "--web", web)
        with open(BUILT, "rb") as f:
            cls.built = f.read()
        cls.doc = json.loads(cls.built)
        cls.robot = h.request_json(cls.server.port, "GET", "/v1/robots")[2]["default_robot"]

    @classmethod
    def tearDownClass(cls):
        cls.server.stop()

    def call(self, method, path, body=None):
        scene = "cell-r" if "{robot}" in path else "cell"  # each variant its own scene: they share one robot
        path = path.replace("{robot}", self.robot).replace("{scene}", scene)
        return h.request(self.server.port, method.upper(), path, body)

    def check(self, answer, schema):
        resolver = jsonschema.RefResolver(base_uri="", referrer=self.doc)
        jsonschema.Draft202012Validator(schema, resolver=resolver).validate(answer)

    def response_schema(self, path, method, status):
        responses = self.doc["paths"][path][method]["responses"]
        return responses.get(str(status), responses["default"])["content"]["application/json"]["schema"]

    def test_served_document_is_the_built_one(self):
        status, headers, body = self.call("get", "/v1/openapi.json")
        self.assertEqual(status, 200)
        self.assertTrue(headers["content-type"].startswith("application/json"), headers)
        self.assertEqual(body, self.built)
        self.assertEqual(self.doc["openapi"], "3.1.0")

    def test_every_route_of_the_server_is_documented_and_nothing_else(self):
        documented = {(p, m) for p, ops in self.doc["paths"].items() for m in ops}
        self.assertEqual(documented, server_routes())

    def test_every_documented_operation_is_answered(self):
        ops = [(p, m) for p, item in self.doc["paths"].items() for m in item]
        order = {"put": 0, "get": 1, "post": 1, "delete": 2}  # the scene exists before it is read and deleted
        for path, method in sorted(ops, key=lambda o: order[o[1]]):
            suffix = re.sub(r"^/v1(/robots/\{robot\})?", "", path)
            status, _, body = self.call(method, path, BODIES.get(suffix) if method in ("post", "put") else None)
            self.assertNotIn(status, (404, 405), "%s %s: %s" % (method, path, body[:200]))
            documented = self.doc["paths"][path][method]["responses"]
            self.assertIn(str(status), documented, "%s %s answered %d: %s" % (method, path, status, body[:200]))
            if status < 300 and "application/json" in documented[str(status)]["content"]:
                self.check(json.loads(body), self.response_schema(path, method, status))

    def test_error_answers_validate_against_the_error_body(self):
        for method, path, body in [("post", "/v1/plan", {"start": {"id": 1}, "goal": {"point": [0.1, 0.2]}}),
                                   ("get", "/v1/scenes/missing", None), ("post", "/v1/fk", b"{not json")]:
            status, _, data = self.call(method, path, body)
            self.assertGreaterEqual(status, 400)
            self.check(json.loads(data), self.doc["components"]["schemas"]["error_response"])

    def test_a_wrong_answer_fails_its_schema(self):
        status, _, body = self.call("post", "/v1/fk", BODIES["/fk"])
        self.assertEqual(status, 200)
        answer = json.loads(body)
        answer["tip"] = "nowhere"
        with self.assertRaises(jsonschema.ValidationError):
            self.check(answer, self.response_schema("/v1/fk", "post", 200))

    def test_with_access_control_the_document_needs_no_token(self):
        tokens = os.path.join(self.dir, "tokens.txt")
        with open(tokens, "w") as f:
            f.write("%s reader read\n" % ("r" * 32))
        server = h.Server(self.store, "--auth-tokens", tokens)
        try:
            status, _, body = h.request(server.port, "GET", "/v1/openapi.json")
            self.assertEqual(status, 200)
            self.assertEqual(body, self.built)
            self.assertEqual(h.request(server.port, "GET", "/v1/roadmap")[0], 401)
        finally:
            server.stop()

    def test_request_bodies_validate_against_their_schemas(self):
        for path, method in [("/v1/plan", "post"), ("/v1/fk", "post"), ("/v1/scenes/{scene}", "put")]:
            schema = self.doc["paths"][path][method]["requestBody"]["content"]["application/json"]["schema"]
            self.check(BODIES[path[len("/v1"):]], schema)


if __name__ == "__main__":
    unittest.main()
