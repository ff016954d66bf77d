#!/usr/bin/env python3
"""Builds the OpenAPI 3.1 document of the HTTP API (docs/http.md) from the JSON Schemas of schema/http/.

    scripts/openapi.py --schemas schema/http --out build/openapi.json [--cpp build/server/openapi_document.cpp]

Every schema file becomes components/schemas/<file name without .json>, its references rewritten to point
there. --cpp also writes the document as a C++ string, which roadmap-server serves at GET /v1/openapi.json.
"""
import argparse
import json
import os
import sys

# method, path, request schema (None: no body), {status: response schema}, served under /v1/robots/{robot}/ too
ENDPOINTS = [
    ("get", "/v1/health", None, {"200": "health_response", "503": "health_response"}, True),
    ("get", "/v1/roadmap", None, {"200": "roadmap_response"}, True),
    ("post", "/v1/fk", "fk_request", {"200": "fk_response"}, True),
    ("post", "/v1/plan", "plan_request", {"200": "plan_response"}, True),
    ("post", "/v1/ik", "plan_request", {"200": "ik_response"}, True),
    ("post", "/v1/plan/batch", "batch_request", {"200": "batch_response"}, True),
    ("post", "/v1/reach", "reach_request", {"200": "reach_response"}, True),
    ("get", "/v1/scenes", None, {"200": "scene_list_response"}, True),
    ("get", "/v1/scenes/{scene}", None, {"200": "scene_response"}, True),
    ("put", "/v1/scenes/{scene}", "scene_request", {"200": "scene_response", "201": "scene_response"}, True),
    ("delete", "/v1/scenes/{scene}", None, {"200": "scene_delete_response"}, True),
    ("get", "/v1/robots", None, {"200": "robots_response"}, False),
    ("get", "/metrics", None, {"200": "text/plain"}, False),
    ("get", "/v1/openapi.json", None, {"200": "openapi"}, False),
    ("get", "/", None, {"200": "text/html"}, False),
]

PARAMETERS = {
    "robot": {"name": "robot", "in": "path", "required": True, "description": "a robot of the store",
              "schema": {"$ref": "#/components/schemas/common/definitions/robot_name"}},
    "scene": {"name": "scene", "in": "path", "required": True, "description": "a scene's name",
              "schema": {"$ref": "#/components/schemas/common/definitions/scene_name"}},
}
POINTS = {"name": "points", "in": "query", "required": False,
          "description": "adds `sample`: at most this many of the scene's cloud points",
          "schema": {"type": "integer", "minimum": 0, "maximum": 100000}}


def rewrite_refs(node, stem):
    """Points every $ref of schema file `stem` into components/schemas; drops $schema and $id."""
    if isinstance(node, list):
        return [rewrite_refs(v, stem) for v in node]
    if not isinstance(node, dict):
        return node
    out = {}
    for key, value in node.items():
        if key in ("$schema", "$id"):
            continue
        if key == "$ref":
            target, _, pointer = value.partition("#")
            target_stem = target[:-len(".json")] if target else stem
            if target and not target.endswith(".json"):
                raise ValueError(f"{stem}.json: $ref {value!r} names no .json file")
            out[key] = f"#/components/schemas/{target_stem}{pointer}"
        else:
            out[key] = rewrite_refs(value, stem)
    return out


def load_schemas(folder):
    schemas = {}
    for name in sorted(os.listdir(folder)):
        if name.endswith(".json"):
            with open(os.path.join(folder, name), encoding="utf-8") as f:
                schemas[name[:-len(".json")]] = rewrite_refs(json.load(f), name[:-len(".json")])
    return schemas


def schema_ref(stem, schemas):
    if stem not in schemas:
        raise ValueError(f"no schema {stem}.json in the schema folder")
    return {"$ref": f"#/components/schemas/{stem}"}


def response(what, schemas):
    if what == "text/plain":
        return {"description": "Prometheus text format", "content": {"text/plain": {"schema": {"type": "string"}}}}
    if what == "text/html":
        return {"description": "the 3D viewer (and every file of its directory under /)",
                "content": {"text/html": {"schema": {"type": "string"}}}}
    if what == "openapi":
        return {"description": "this document", "content": {"application/json": {"schema": {"type": "object"}}}}
    return {"description": schemas[what].get("title", what), "content": {"application/json": {"schema": schema_ref(what, schemas)}}}


def operation(method, path, request, responses, schemas, prefixed):
    op = {"operationId": ("robot_" if prefixed else "") + method + path.replace("/", "_").replace("{", "").replace("}", "").rstrip("_"),
          "responses": {}}
    names = [p.strip("{}") for p in path.split("/") if p.startswith("{")]
    params = [PARAMETERS[n] for n in names]
    if method == "get" and path.endswith("/scenes/{scene}"):
        params.append(POINTS)
    if params:
        op["parameters"] = params
    if request:
        content = {"application/json": {"schema": schema_ref(request, schemas)}}
        if request == "scene_request":
            content["application/octet-stream"] = {"schema": {"type": "string", "contentMediaType": "application/octet-stream"}}
        op["requestBody"] = {"required": True, "content": content}
    for status, what in responses.items():
        op["responses"][status] = response(what, schemas)
    op["responses"]["default"] = {"description": "an error: its code and message (docs/http.md, Errors)",
                                  "content": {"application/json": {"schema": schema_ref("error_response", schemas)}}}
    return op


def build(folder):
    schemas = load_schemas(folder)
    paths = {}
    for method, path, request, responses, per_robot in ENDPOINTS:
        variants = [(path, False)] + ([("/v1/robots/{robot}" + path[len("/v1"):], True)] if per_robot else [])
        for p, prefixed in variants:
            paths.setdefault(p, {})[method] = operation(method, p, request, responses, schemas, prefixed)
    return {
        "openapi": "3.1.0",
        "info": {"title": "continuum-roadmap HTTP API", "version": "1",
                 "description": "Path planning queries over a precomputed roadmap (docs/http.md)."},
        "jsonSchemaDialect": "https://json-schema.org/draft/2020-12/schema",
        "paths": paths,
        "components": {"schemas": schemas},
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--schemas", required=True, help="the folder of JSON Schemas (schema/http)")
    ap.add_argument("--out", required=True, help="where to write the OpenAPI document")
    ap.add_argument("--cpp", help="also write it as a C++ source defining roadmap::server::openApiDocument()")
    args = ap.parse_args()
    try:
        text = json.dumps(build(args.schemas), indent=1, sort_keys=True) + "\n"
    except (OSError, ValueError) as e:
        sys.exit(f"openapi.py: {e}")
    with open(args.out, "w", encoding="utf-8") as f:
        f.write(text)
    if args.cpp:
        if ")openapi\"" in text:
            sys.exit("openapi.py: the document holds the raw string's delimiter")
        with open(args.cpp, "w", encoding="utf-8") as f:
            f.write("// Generated by scripts/openapi.py from schema/http/.\n#include \"openapi_document.h\"\n\n"
                    "const std::string& roadmap::server::openApiDocument() {\n"
                    f"  static const std::string doc = R\"openapi({text})openapi\";\n  return doc;\n}}\n")


if __name__ == "__main__":
    main()
