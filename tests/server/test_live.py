"""What a dashboard needs beside the job API (server/http/router_live.cc): the speeds of a
running job as they finish (GET /v1/jobs/{id}/speeds?since=N, with ETag and 304), the views of
a result (?view=full|bifurcation|summary), gzip Content-Encoding, the bundled examples
(/v1/examples) and the dashboard's own files (/, /dashboard/...)."""

import gzip
import json
import os
import time
import unittest

import harness
from harness import ServerTest, adiletta_job


def speeds_of(s, job_id, since=0, view=None, headers=None):
    path = "/v1/jobs/%s/speeds?since=%d" % (job_id, since)
    if view:
        path += "&view=" + view
    return s.get(path, headers=headers)


class LiveTest(ServerTest):
    def test_speeds_while_running_then_complete(self):
        s = self.server("--workers", "1", "--threads-per-job", "1")
        job = harness.slow_job(name="live", speeds=6, revolutions=400)
        job_id = s.submit(job).json()["id"]
        # While it runs: the speeds finished so far, complete false.
        deadline = time.monotonic() + harness.JOB_TIMEOUT
        seen_partial = None
        while time.monotonic() < deadline:
            r = speeds_of(s, job_id)
            self.assertEqual(r.status, 200, r)
            body = r.json()
            if body["state"] == "running" and 0 < len(body["speeds"]) < 6:
                seen_partial = body
                break
            if body["complete"]:
                break
            time.sleep(0.05)
        self.assertIsNotNone(seen_partial, "never saw a running job with some speeds done")
        self.assertFalse(seen_partial["complete"])
        self.assertEqual(seen_partial["speeds_total"], 6)
        self.assertEqual(seen_partial["next_since"], len(seen_partial["speeds"]))
        self.assertEqual([x["done_seq"] for x in seen_partial["speeds"]],
                         list(range(1, len(seen_partial["speeds"]) + 1)))
        # One thread per job: the speeds finish in order.
        self.assertEqual([x["index"] for x in seen_partial["speeds"]],
                         list(range(len(seen_partial["speeds"]))))
        for x in seen_partial["speeds"]:
            self.assertEqual(x["rpm"], job["sweep"]["speeds_rpm"][x["index"]])
            self.assertIn("journal_left", x["poincare"])
            self.assertTrue(x["links"]["orbit"].endswith("/speeds/%d/orbit" % x["index"]))

        done = s.wait_finished(job_id)
        self.assertEqual(done["state"], "succeeded")
        # The cursor: only the speeds after `since`.
        since = seen_partial["next_since"]
        rest = speeds_of(s, job_id, since=since).json()
        self.assertTrue(rest["complete"])
        self.assertEqual([x["done_seq"] for x in rest["speeds"]], list(range(since + 1, 7)))
        self.assertEqual(rest["next_since"], 6)
        self.assertEqual(speeds_of(s, job_id, since=6).json()["speeds"], [])
        # The partial entries are the result's entries.
        result = s.get("/v1/jobs/%s/result" % job_id).json()
        everything = speeds_of(s, job_id).json()["speeds"]
        self.assertEqual(len(everything), 6)
        for x in everything:
            entry = dict(x)
            del entry["done_seq"]
            self.assertEqual(entry, result["speeds"][x["index"]])

        # The document as submitted, byte for byte.
        self.assertEqual(s.get("/v1/jobs/%s/document" % job_id).json(), job)

        # ETag and 304.
        r = speeds_of(s, job_id)
        etag = r.headers["etag"]
        self.assertTrue(etag.startswith('"'))
        self.assertEqual(speeds_of(s, job_id, headers={"If-None-Match": etag}).status, 304)

    def test_views_gzip_and_errors(self):
        s = self.server("--workers", "1")
        job_id = s.submit(adiletta_job(name="views")).json()["id"]
        self.assertEqual(s.wait_finished(job_id)["state"], "succeeded")
        full = s.get("/v1/jobs/%s/result" % job_id)
        summary = s.get("/v1/jobs/%s/result?view=summary" % job_id).json()
        bifurcation = s.get("/v1/jobs/%s/result?view=bifurcation" % job_id).json()
        for k, speed in enumerate(full.json()["speeds"]):
            self.assertNotIn("poincare", summary["speeds"][k])
            self.assertEqual(set(bifurcation["speeds"][k]["poincare"]), {speed["observed_element"]})
            self.assertEqual(bifurcation["speeds"][k]["poincare"][speed["observed_element"]],
                             speed["poincare"][speed["observed_element"]])
            reduced = dict(speed)
            del reduced["poincare"]
            self.assertEqual(summary["speeds"][k], reduced)
        self.assertLess(len(json.dumps(summary)), len(full.body))
        self.assertEqual(s.get("/v1/jobs/%s/speeds?view=summary" % job_id).json()["speeds"][0]
                         .get("poincare"), None)

        # gzip: the result document (stored compressed) and a JSON response (compressed here).
        for path in ("/v1/jobs/%s/result" % job_id, "/v1/jobs/%s/speeds?since=0" % job_id,
                     "/v1/openapi.json"):
            plain = s.get(path)
            packed = s.get(path, headers={"Accept-Encoding": "gzip, deflate"})
            self.assertEqual(packed.status, 200, path)
            self.assertEqual(packed.headers.get("content-encoding"), "gzip", path)
            self.assertIn("Accept-Encoding", packed.headers.get("vary", ""), path)
            self.assertIn("Accept-Encoding", plain.headers.get("vary", ""), path)
            self.assertNotIn("content-encoding", plain.headers, path)
            self.assertEqual(gzip.decompress(packed.body), plain.body, path)
            self.assertLess(len(packed.body), len(plain.body), path)
            self.assertNotEqual(packed.headers["etag"], plain.headers["etag"], path)
            again = s.get(path, headers={"Accept-Encoding": "gzip",
                                         "If-None-Match": packed.headers["etag"]})
            self.assertEqual(again.status, 304, path)
            # The identity form's tag does not validate the gzip form.
            other = s.get(path, headers={"Accept-Encoding": "gzip",
                                         "If-None-Match": plain.headers["etag"]})
            self.assertEqual(other.status, 200, path)
        refused = s.get("/v1/openapi.json", headers={"Accept-Encoding": "gzip;q=0, identity"})
        self.assertNotIn("content-encoding", refused.headers)

        # Bad parameters: 400 naming each parameter.
        r = s.get("/v1/jobs/%s/speeds?since=-1&view=nope&x=1" % job_id)
        self.assertProblem(r, 400, "bad-request")
        self.assertEqual([e["parameter"] for e in r.json()["errors"]], ["since", "view", "x"])
        r = s.get("/v1/jobs/%s/result?view=everything" % job_id)
        self.assertProblem(r, 400, "bad-request")
        self.assertProblem(s.get("/v1/jobs/%s/speeds" % ("0" * 32)), 404, "not-found")

    def test_examples_and_dashboard(self):
        s = self.server()
        listing = s.get("/v1/examples").json()["examples"]
        names = {e["name"] for e in listing}
        on_disk = {f[:-5] for f in os.listdir(harness.EXAMPLES) if f.endswith(".json")}
        self.assertEqual(names, on_disk)
        kinds = {e["name"]: e["kind"] for e in listing}
        self.assertEqual(kinds["adiletta_sweep"], "job")
        self.assertEqual(kinds["adiletta_rig"], "scene")
        with open(os.path.join(harness.EXAMPLES, "adiletta_sweep.json"), "rb") as f:
            self.assertEqual(s.get("/v1/examples/adiletta_sweep").body, f.read())
        self.assertProblem(s.get("/v1/examples/nope"), 404, "not-found")

        page = s.get("/")
        self.assertIn("text/html", page.headers["content-type"])
        if page.status == 404:
            # Built without npm: the page says why.
            self.assertIn(b"dashboard assets were not built", page.body)
            return
        self.assertEqual(page.status, 200)
        self.assertIn("default-src 'self'", page.headers["content-security-policy"])
        for name, kind in (("app.js", "text/javascript"), ("uplot.js", "text/javascript"),
                           ("app.css", "text/css"), ("uplot.css", "text/css")):
            r = s.get("/dashboard/" + name)
            self.assertEqual(r.status, 200, name)
            self.assertIn(kind, r.headers["content-type"])
            self.assertIn(("/dashboard/" + name).encode(), page.body)
        with open(os.path.join(harness.SOURCE_DIR, "clients", "dashboard", "src", "app.js"), "rb") as f:
            self.assertEqual(s.get("/dashboard/app.js").body, f.read())
        self.assertProblem(s.get("/dashboard/nope.js"), 404, "not-found")


if __name__ == "__main__":
    unittest.main(verbosity=2)
