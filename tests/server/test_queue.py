"""The bounded queue and the worker pool: a full queue is 503 with Retry-After on submission
(/readyz stays 200 and reports it), cancelling a queued and a running job, and the metrics that show it."""

import re
import unittest

import harness
from harness import ServerTest

RETRY_AFTER = 7


def metric(text, name, labels=""):
    """The value of one sample of the Prometheus text `text` (labels as written, sorted)."""
    pattern = r"^%s%s (\S+)$" % (re.escape(name), re.escape("{%s}" % labels) if labels else "")
    m = re.search(pattern, text, re.M)
    return float(m.group(1)) if m else None


class QueueTest(ServerTest):
    def test_full_queue_cancel_and_metrics(self):
        s = self.server("--workers", "1", "--queue-size", "1", "--retry-after", str(RETRY_AFTER))
        self.assertEqual(s.get("/readyz").status, 200)
        running = s.submit(harness.long_job("running")).json()["id"]
        s.wait_for(running, ("running",))
        queued = s.submit(harness.long_job("queued"))
        self.assertEqual(queued.status, 202, queued)
        queued = queued.json()["id"]
        self.assertEqual(s.job(queued)["state"], "queued")

        full = s.submit(harness.long_job("refused"))
        p = self.assertProblem(full, 503, "queue-full")
        self.assertEqual(full.headers["retry-after"], str(RETRY_AFTER))
        # Readiness is "can serve requests": a full queue refuses submissions only, so that a
        # load balancer keeps routing the status polls of the running job here.
        ready = s.get("/readyz")
        self.assertEqual(ready.status, 200, ready)
        self.assertTrue(ready.json()["queue"]["full"])
        self.assertTrue(all(ready.json()["checks"].values()), ready)

        m = s.get("/metrics")
        self.assertEqual(m.status, 200)
        self.assertTrue(m.headers["content-type"].startswith("text/plain; version=0.0.4"))
        text = m.body.decode()
        self.assertEqual(metric(text, "rotordem_queue_depth"), 1)
        self.assertEqual(metric(text, "rotordem_queue_capacity"), 1)
        self.assertEqual(metric(text, "rotordem_workers"), 1)
        self.assertEqual(metric(text, "rotordem_workers_busy"), 1)
        self.assertEqual(metric(text, "rotordem_jobs", 'state="running"'), 1)
        self.assertEqual(metric(text, "rotordem_jobs", 'state="queued"'), 1)
        self.assertEqual(metric(text, "rotordem_http_requests_total",
                                'route="/v1/jobs",method="POST",status="503"'), 1)

        # A queued job is cancelled at once and frees its place in the queue.
        c = s.request("POST", "/v1/jobs/%s/cancel" % queued)
        self.assertEqual(c.status, 200, c)
        self.assertEqual(c.json()["state"], "cancelled")
        self.assertIsNone(c.json()["timings"]["started"])
        again = s.request("POST", "/v1/jobs/%s/cancel" % queued)
        self.assertEqual((again.status, again.json()["state"]), (200, "cancelled"))
        after = s.submit(harness.long_job("after"))
        self.assertEqual(after.status, 202, after)
        after = after.json()["id"]

        # A running job goes through cancelling (the sweep stops at its next check).
        c = s.request("POST", "/v1/jobs/%s/cancel" % running)
        self.assertEqual(c.status, 202, c)
        self.assertIn(c.json()["state"], ("cancelling", "cancelled"))
        j = s.wait_finished(running, timeout=30)
        self.assertEqual(j["state"], "cancelled")
        self.assertEqual(j["error"]["reason"], "cancelled on request")
        self.assertLess(j["progress"]["speeds_done"], j["progress"]["speeds_total"])
        self.assertIsNone(j["links"].get("result"))

        # The next job starts; cancel it too, then a small one runs to the end.
        s.wait_for(after, ("running",))
        s.request("POST", "/v1/jobs/%s/cancel" % after)
        self.assertEqual(s.wait_finished(after, timeout=30)["state"], "cancelled")
        small = s.submit(harness.adiletta_job()).json()["id"]
        done = s.wait_finished(small)
        self.assertEqual(done["state"], "succeeded")
        self.assertEqual(s.get("/readyz").status, 200)
        self.assertEqual(s.request("DELETE", "/v1/jobs/" + running).status, 204)

        text = s.get("/metrics").body.decode()
        self.assertEqual(metric(text, "rotordem_jobs_finished_total", 'state="cancelled"'), 2)
        self.assertEqual(metric(text, "rotordem_jobs_finished_total", 'state="succeeded"'), 1)
        self.assertGreaterEqual(metric(text, "rotordem_steps_simulated_total"), done["steps"])
        self.assertEqual(metric(text, "rotordem_workers_busy"), 0)
        self.assertEqual(metric(text, "rotordem_jobs", 'state="cancelled"'), 2)  # one deleted
        # The latency histogram: cumulative buckets, +Inf equal to the count.
        buckets = [float(v) for v in re.findall(
            r'^rotordem_http_request_duration_seconds_bucket\{route="/v1/jobs",le="[^"]+"\} (\S+)$',
            text, re.M)]
        self.assertGreater(len(buckets), 2)
        self.assertEqual(buckets, sorted(buckets))
        self.assertEqual(buckets[-1], metric(text, "rotordem_http_request_duration_seconds_count",
                                             'route="/v1/jobs"'))


if __name__ == "__main__":
    unittest.main(verbosity=2)
