"""Every API error is application/problem+json (RFC 9457) with the right status and type:
malformed JSON with the byte offset, invalid jobs with every error's JSON Pointer (one check per
bundled invalid example), limits, 404, 405 with Allow, 409, 415."""

import glob
import json
import os
import unittest

import harness
from harness import SharedServerTest, adiletta_job

INVALID = os.path.join(harness.EXAMPLES, "invalid")
MAX_STEPS = 5e8  # the long job (1e8 steps) fits, 1e7 revolutions do not


def expectations(name):
    with open(os.path.join(INVALID, name + ".expect.json")) as f:
        e = json.load(f)
    return e if isinstance(e, list) else [e]


class ErrorsTest(SharedServerTest):
    server_args = ("--workers", "1", "--max-steps", str(MAX_STEPS))

    def test_malformed_json_gives_the_byte_offset(self):
        body = '{"a": [1, 2,, 3]}'
        p = self.assertProblem(self.s.submit(body), 400, "malformed-json")
        self.assertEqual(p["offset"], body.index(",,") + 1)
        self.assertIn("byte offset %d" % p["offset"], p["detail"])
        self.assertEqual(p["errors"][0]["pointer"], "/a/2")
        self.assertEqual(p["instance"], "/v1/jobs")

        p = self.assertProblem(self.s.submit(""), 400, "malformed-json")
        self.assertEqual(p["offset"], 0)

    def test_bundled_malformed_example(self):
        with open(os.path.join(INVALID, "malformed_json.json"), "rb") as f:
            body = f.read()
        (expect,) = expectations("malformed_json")
        p = self.assertProblem(self.s.submit(body), 400, "malformed-json")
        self.assertEqual(p["errors"][0]["pointer"], expect["pointer"])
        self.assertIn(expect["message_contains"], p["errors"][0]["message"])
        line = body[:p["offset"]].count(b"\n") + 1
        self.assertIn("line %d" % line, p["errors"][0]["message"])

    def check_invalid(self, job, expected, prefix=""):
        r = self.s.submit(job)
        if all(e["layer"] == "syntax" for e in expected):  # e.g. 1e999: not representable
            p = self.assertProblem(r, 400, "malformed-json")
            self.assertIsInstance(p["offset"], int)
        else:
            p = self.assertProblem(r, 422, "invalid-job")
            self.assertNotIn("offset", p)
        got = {(e["pointer"], e["message"]) for e in p["errors"]}
        for e in expected:
            pointer = prefix + e["pointer"]
            matches = [m for ptr, m in got if ptr == pointer and e["message_contains"] in m]
            self.assertTrue(matches, "%s: %r not in %s" % (pointer, e["message_contains"], got))
        self.assertEqual(len(p["errors"]), len(got))

    def test_invalid_job_examples(self):
        names = sorted(os.path.basename(f)[:-len(".json")]
                       for f in glob.glob(os.path.join(INVALID, "job_*.json"))
                       if not f.endswith(".expect.json"))
        self.assertGreaterEqual(len(names), 5)
        for name in names:
            with self.subTest(example=name):
                with open(os.path.join(INVALID, name + ".json")) as f:
                    self.check_invalid(json.load(f), expectations(name))

    def test_invalid_scene_examples_inside_a_job(self):
        names = sorted(os.path.basename(f)[:-len(".json")]
                       for f in glob.glob(os.path.join(INVALID, "*.json"))
                       if not f.endswith(".expect.json")
                       and not os.path.basename(f).startswith(("job_", "malformed_json")))
        self.assertGreaterEqual(len(names), 5)
        for name in names:
            with self.subTest(example=name):
                with open(os.path.join(INVALID, name + ".json")) as f:
                    scene = f.read()  # embedded verbatim: the text may not survive json.load
                job = ('{"name": "wrapped", "sweep": {"speeds_rpm": [3000.0]}, "scene": %s}'
                       % scene)
                self.check_invalid(job, expectations(name), prefix="/scene")

    def test_every_error_is_reported(self):
        job = adiletta_job()
        job["scene"]["elements"][0]["mass"] = -1.0
        job["run"]["revolutions"] = -5
        job["numerics"]["dt"] = -1.0
        p = self.assertProblem(self.s.submit(job), 422, "invalid-job")
        pointers = {e["pointer"] for e in p["errors"]}
        self.assertTrue({"/scene/elements/0/mass", "/run/revolutions", "/numerics/dt"}
                        <= pointers, pointers)

    def test_limits(self):
        job = adiletta_job(revolutions=10000000)
        r = self.s.submit(job)
        p = self.assertProblem(r, 422, "limit-exceeded")
        limits = {e["limit"]: e for e in p["errors"]}
        self.assertIn("max_steps", limits)
        self.assertEqual(limits["max_steps"]["maximum"], MAX_STEPS)
        self.assertGreater(limits["max_steps"]["value"], MAX_STEPS)
        for limit in limits:
            self.assertIn(limit, p["detail"])
        self.assertGreater(p["cost"]["steps"], MAX_STEPS)
        # Nothing was stored.
        self.assertEqual([j for j in self.s.get("/v1/jobs?limit=500").json()["jobs"]
                          if j["name"] == job["name"] and j["cost"]["steps"] > MAX_STEPS], [])

    def test_unsupported_media_type(self):
        r = self.s.request("POST", "/v1/jobs", body=json.dumps(adiletta_job()),
                           headers={"Content-Type": "text/plain"})
        self.assertProblem(r, 415, "unsupported-media-type")
        ok = self.s.request("POST", "/v1/jobs", body=json.dumps(adiletta_job(name="charset")),
                            headers={"Content-Type": "application/json; charset=utf-8"})
        self.assertEqual(ok.status, 202, ok)

    def test_not_found(self):
        p = self.assertProblem(self.s.get("/v1/jobs/" + "0" * 32), 404, "not-found")
        self.assertEqual(p["instance"], "/v1/jobs/" + "0" * 32)
        self.assertProblem(self.s.get("/v1/jobs/not-an-id"), 404, "not-found")
        self.assertProblem(self.s.get("/v1/jobs/%s/result" % ("f" * 32)), 404, "not-found")
        self.assertProblem(self.s.request("POST", "/v1/jobs/%s/cancel" % ("a" * 32)), 404,
                           "not-found")
        self.assertProblem(self.s.get("/v2/jobs"), 404, "not-found")
        self.assertProblem(self.s.get("/v1/jobs/"), 404, "not-found")
        self.assertProblem(self.s.get("//"), 404, "not-found")  # "/" is the dashboard
        self.assertProblem(self.s.get("/dashboard/nope.js"), 404, "not-found")
        self.assertProblem(self.s.get("/v1/problems/nope"), 404, "not-found")

    def test_method_not_allowed(self):
        for method, path, allow in [("PUT", "/v1/jobs", "GET, HEAD, POST"),
                                    ("DELETE", "/v1/jobs/%s/cancel" % ("0" * 32), "POST"),
                                    ("POST", "/livez", "GET, HEAD"),
                                    ("PATCH", "/v1/jobs/%s" % ("0" * 32), "GET, HEAD, DELETE")]:
            with self.subTest(method=method, path=path):
                r = self.s.request(method, path)
                self.assertProblem(r, 405, "method-not-allowed")
                self.assertEqual(r.headers["allow"], allow)

    def test_conflicts(self):
        long = self.s.submit(harness.long_job()).json()["id"]
        self.s.wait_for(long, ("running",))
        p = self.assertProblem(self.s.get("/v1/jobs/%s/result" % long), 409, "result-not-ready")
        self.assertEqual(p["state"], "running")
        self.assertProblem(self.s.get("/v1/jobs/%s/result.h5" % long), 409, "result-not-ready")
        self.assertProblem(self.s.get("/v1/jobs/%s/speeds/0/orbit" % long), 409,
                           "result-not-ready")
        p = self.assertProblem(self.s.request("DELETE", "/v1/jobs/" + long), 409,
                               "job-not-finished")
        self.assertEqual(p["state"], "running")
        self.assertEqual(self.s.request("POST", "/v1/jobs/%s/cancel" % long).status, 202)
        self.assertEqual(self.s.wait_finished(long)["state"], "cancelled")
        p = self.assertProblem(self.s.get("/v1/jobs/%s/result" % long), 409, "result-not-ready")
        self.assertEqual(p["state"], "cancelled")

        done = self.s.submit(adiletta_job(name="done")).json()["id"]
        self.assertEqual(self.s.wait_finished(done)["state"], "succeeded")
        p = self.assertProblem(self.s.request("POST", "/v1/jobs/%s/cancel" % done), 409,
                               "job-finished")
        self.assertEqual(p["state"], "succeeded")

    def test_bad_idempotency_key(self):
        r = self.s.submit(adiletta_job(), headers={"Idempotency-Key": "x" * 300})
        p = self.assertProblem(r, 400, "bad-request")
        self.assertEqual(p["errors"][0]["header"], "Idempotency-Key")

    def test_problem_types_are_served(self):
        with open(os.path.join(harness.SOURCE_DIR, "api", "openapi.json")) as f:
            slugs = json.load(f)["paths"]["/v1/problems/{slug}"]["get"]["parameters"][0][
                "schema"]["enum"]
        self.assertIn("queue-full", slugs)
        for slug in slugs:
            r = self.s.get("/v1/problems/" + slug)
            self.assertEqual(r.status, 200, slug)
            t = r.json()
            self.assertEqual(t["type"], "/v1/problems/" + slug)
            self.assertTrue(t["title"] and t["description"])


if __name__ == "__main__":
    unittest.main(verbosity=2)
