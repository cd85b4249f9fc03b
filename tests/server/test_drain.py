"""SIGTERM/SIGINT drain: no new connections or jobs, running jobs finish within the grace period
or are put back to `queued` (nothing half-written), the server exits 0, and the next start runs
what was left."""

import http.client
import json
import os
import signal
import sqlite3
import time
import unittest

import harness
from harness import ServerTest


def stored(server):
    with sqlite3.connect(os.path.join(server.data_dir, "rotordem.sqlite3")) as db:
        return {row[0]: row[1:] for row in db.execute(
            "SELECT id, state, started_ms, attempts FROM jobs")}


def job_files(server, job_id):
    directory = os.path.join(server.data_dir, "jobs", job_id)
    return sorted(os.listdir(directory)) if os.path.isdir(directory) else []


class DrainTest(ServerTest):
    def test_grace_over_requeues(self):
        s = self.server("--workers", "1", "--drain-grace", "1")
        running = s.submit(harness.long_job("running")).json()["id"]
        waiting = s.submit(harness.long_job("waiting")).json()["id"]
        s.wait_for(running, ("running",))
        start = time.monotonic()
        self.assertEqual(s.stop(signal.SIGTERM), 0)
        elapsed = time.monotonic() - start
        self.assertLess(elapsed, 15.0, "the drain took %.1f s with a 1 s grace" % elapsed)
        jobs = stored(s)
        self.assertEqual(jobs[running], ("queued", 0, 1))
        self.assertEqual(jobs[waiting], ("queued", 0, 0))
        self.assertEqual(job_files(s, running), [])
        self.assertIn("queued again", s.log_text())

        s2 = self.server("--workers", "1", "--drain-grace", "1")
        j = s2.wait_for(running, ("running",))
        self.assertEqual(j["attempts"], 2)
        self.assertEqual(s2.job(waiting)["state"], "queued")
        self.assertEqual(s2.stop(signal.SIGINT), 0)

    def test_running_job_finishes_within_the_grace(self):
        s = self.server("--workers", "1", "--drain-grace", "60")
        job_id = s.submit(harness.slow_job("finishing")).json()["id"]
        s.wait_for(job_id, ("running",))
        # Connections opened before the signal stay usable; new ones are refused.
        conns = [http.client.HTTPConnection("127.0.0.1", s.port, timeout=30) for _ in range(2)]
        for c in conns:
            c.connect()
        s.send_signal(signal.SIGTERM)
        time.sleep(0.3)
        conns[0].request("POST", "/v1/jobs", body=json.dumps(harness.adiletta_job()),
                         headers={"Content-Type": "application/json"})
        r = conns[0].getresponse()
        body = json.loads(r.read())
        self.assertEqual((r.status, body["type"]), (503, "/v1/problems/shutting-down"))
        self.assertTrue(r.getheader("Retry-After"))
        self.assertEqual(r.getheader("Connection"), "close")
        conns[1].request("GET", "/readyz")
        r = conns[1].getresponse()
        body = json.loads(r.read())
        self.assertEqual(r.status, 503)
        self.assertFalse(body["checks"]["not_draining"])
        for c in conns:
            c.close()
        with self.assertRaises(OSError):
            http.client.HTTPConnection("127.0.0.1", s.port, timeout=5).request("GET", "/livez")

        self.assertEqual(s.wait(60), 0)
        state, started, attempts = stored(s)[job_id]
        self.assertEqual((state, attempts), ("succeeded", 1))
        self.assertEqual(job_files(s, job_id),
                         ["result.h5", "summary-bifurcation.json", "summary-bifurcation.json.gz",
                          "summary-summary.json", "summary-summary.json.gz", "summary.json",
                          "summary.json.gz"])

    def test_second_signal_ends_the_grace(self):
        s = self.server("--workers", "1", "--drain-grace", "300")
        job_id = s.submit(harness.long_job()).json()["id"]
        s.wait_for(job_id, ("running",))
        start = time.monotonic()
        s.send_signal(signal.SIGTERM)
        time.sleep(0.5)
        self.assertTrue(s.alive())
        s.send_signal(signal.SIGTERM)
        self.assertEqual(s.wait(30), 0)
        self.assertLess(time.monotonic() - start, 20.0)
        self.assertEqual(stored(s)[job_id][0], "queued")

    def test_idle_server_stops_at_once(self):
        s = self.server("--workers", "2")
        start = time.monotonic()
        self.assertEqual(s.stop(signal.SIGTERM), 0)
        self.assertLess(time.monotonic() - start, 5.0)
        self.assertIn("stopped", s.log_text())


if __name__ == "__main__":
    unittest.main(verbosity=2)
