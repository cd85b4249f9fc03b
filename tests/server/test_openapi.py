"""api/openapi.json: served at /v1/openapi.json as written, OpenAPI 3.1 with every $ref
resolvable, every route of the server documented, and real responses valid against its
schemas (JSON Schema 2020-12, with python3-jsonschema)."""

import json
import os
import unittest

import harness
from harness import ServerTest, adiletta_job

try:
    import jsonschema
except ImportError:
    jsonschema = None

ROUTES = {"/livez": {"get"}, "/readyz": {"get"}, "/metrics": {"get"},
          "/v1/openapi.json": {"get"}, "/v1/problems/{slug}": {"get"},
          "/v1/jobs": {"get", "post"}, "/v1/jobs/{id}": {"get", "delete"},
          "/v1/jobs/{id}/cancel": {"post"}, "/v1/jobs/{id}/result": {"get"},
          "/v1/jobs/{id}/result.h5": {"get"}, "/v1/jobs/{id}/speeds/{k}/{series}": {"get"},
          "/v1/jobs/{id}/speeds": {"get"}, "/v1/jobs/{id}/document": {"get"}, "/v1/examples": {"get"}, "/v1/examples/{name}": {"get"},
          "/v1/worker/jobs/{id}/shards/{k}": {"post"},
          "/": {"get"}, "/dashboard/{file}": {"get"}}

with open(os.path.join(harness.SOURCE_DIR, "api", "openapi.json")) as f:
    DOCUMENT = json.load(f)


def refs(node):
    if isinstance(node, dict):
        for k, v in node.items():
            if k == "$ref":
                yield v
            else:
                yield from refs(v)
    elif isinstance(node, list):
        for v in node:
            yield from refs(v)


def resolve(ref):
    assert ref.startswith("#/"), ref
    node = DOCUMENT
    for part in ref[2:].split("/"):
        node = node[part]
    return node


class OpenApiTest(ServerTest):
    def test_document(self):
        self.assertEqual(DOCUMENT["openapi"], "3.1.0")
        self.assertTrue(DOCUMENT["info"]["title"] and DOCUMENT["info"]["version"])
        for ref in set(refs(DOCUMENT)):
            resolve(ref)
        documented = {path: {m for m in item if m != "parameters"}
                      for path, item in DOCUMENT["paths"].items()}
        self.assertEqual(documented, ROUTES)
        ids = [op["operationId"] for item in DOCUMENT["paths"].values()
               for m, op in item.items() if m != "parameters"]
        self.assertEqual(len(ids), len(set(ids)))
        for path, item in DOCUMENT["paths"].items():
            for m, op in item.items():
                if m != "parameters":
                    self.assertIn("405", op["responses"], (path, m))
        if jsonschema is not None:
            for name, schema in DOCUMENT["components"]["schemas"].items():
                jsonschema.Draft202012Validator.check_schema(schema)

    def test_job_schema_is_the_request_body(self):
        """POST /v1/jobs takes the job schema itself (api/schema/job.schema.json, copied in by
        api/tools/sync_openapi_job_schema.py), not a stub."""
        import subprocess
        import sys
        tool = os.path.join(harness.SOURCE_DIR, "api", "tools", "sync_openapi_job_schema.py")
        r = subprocess.run([sys.executable, tool, "--check"], capture_output=True, text=True)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        body = DOCUMENT["paths"]["/v1/jobs"]["post"]["requestBody"]["content"]["application/json"]
        self.assertEqual(body["schema"], {"oneOf": [{"$ref": "#/components/schemas/JobDocument"},
                                                    {"$ref": "#/components/schemas/StudyJobDocument"}]})
        self.assertFalse(DOCUMENT["components"]["schemas"]["JobDocument"]["additionalProperties"])
        if jsonschema is None:
            self.skipTest("python3-jsonschema is not installed")
        with open(os.path.join(harness.EXAMPLES, "adiletta_sweep.json")) as f:
            self.validate(json.load(f), "JobDocument")
        with self.assertRaises(jsonschema.ValidationError):
            self.validate({"name": "x", "scene": {}, "sweep": {}, "colour": 1}, "JobDocument")

    def test_result_schemas_are_closed(self):
        """Every object of the result documents lists its fields (additionalProperties false), so
        validating a real response proves that no field is undocumented."""
        for name in ("Result", "SpeedResult", "FinishedSpeed", "Evidence", "RunSummary",
                     "SpectralComponent", "RubStats", "ElementExtremes", "Divergence",
                     "PoincarePoints", "SpeedsPage", "Example", "ExampleList"):
            schema = DOCUMENT["components"]["schemas"][name]
            self.assertIs(schema.get("additionalProperties"), False, name)
            for field, sub in schema["properties"].items():
                self.assertTrue(sub.get("description") or "$ref" in sub or "allOf" in sub
                                or field in ("links", "units", "view", "state"), (name, field))

    def validate(self, instance, schema_name):
        if jsonschema is None:
            self.skipTest("python3-jsonschema is not installed")
        resolver = jsonschema.RefResolver.from_schema(DOCUMENT)
        jsonschema.Draft202012Validator({"$ref": "#/components/schemas/" + schema_name},
                                        resolver=resolver).validate(instance)

    def test_served_and_responses_match(self):
        s = self.server("--workers", "1")
        served = s.get("/v1/openapi.json")
        self.assertEqual(served.status, 200)
        self.assertEqual(served.json(), DOCUMENT)

        r = s.submit(adiletta_job())
        self.validate(r.json(), "Job")
        job_id = r.json()["id"]
        done = s.wait_finished(job_id)
        self.validate(done, "Job")
        self.validate(s.get("/v1/jobs").json(), "JobList")
        self.validate(s.get("/v1/jobs/%s/result" % job_id).json(), "Result")
        for view in ("full", "bifurcation", "summary"):
            self.validate(s.get("/v1/jobs/%s/result?view=%s" % (job_id, view)).json(), "Result")
            self.validate(s.get("/v1/jobs/%s/speeds?since=1&view=%s" % (job_id, view)).json(),
                          "SpeedsPage")
        self.validate(s.get("/v1/examples").json(), "ExampleList")
        self.validate(s.get("/v1/jobs/%s/document" % job_id).json(), "JobDocument")
        for kind in ("orbit", "poincare", "contact-forces", "bearings"):
            self.validate(s.get("/v1/jobs/%s/speeds/0/%s?count=3" % (job_id, kind)).json(),
                          "SeriesSlice")
        self.validate(s.get("/readyz").json(), "Readiness")
        for problem in [s.submit("{"), s.submit({"name": "x"}), s.get("/nope"),
                        s.request("PUT", "/v1/jobs"),
                        s.submit(adiletta_job(revolutions=1e12)),
                        s.get("/v1/jobs/%s/result.h5" % job_id, headers={"Range": "bytes=9999999999-"})]:
            self.assertEqual(problem.headers["content-type"], "application/problem+json")
            self.validate(problem.json(), "Problem")
        cancelled = s.submit(harness.long_job()).json()["id"]
        self.validate(s.request("POST", "/v1/jobs/%s/cancel" % cancelled).json(), "Job")
        self.validate(s.wait_finished(cancelled), "Job")
        self.validate(s.get("/v1/problems/queue-full").json(), "ProblemType")


if __name__ == "__main__":
    unittest.main(verbosity=2)
