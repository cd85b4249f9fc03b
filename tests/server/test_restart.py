"""A restart with the same data directory: finished jobs and their results are served again; a job
that was running when the server was killed (SIGKILL) runs again, or fails with a reason when its
input cannot be re-read or it was interrupted too often; stale files are cleaned up; a second
server cannot take the same data directory."""

import os
import signal
import sqlite3
import subprocess
import unittest

import harness
from harness import ServerTest, adiletta_job


def store(server):
    return sqlite3.connect(os.path.join(server.data_dir, "rotordem.sqlite3"))


class RestartTest(ServerTest):
    def test_finished_jobs_are_served_again(self):
        s = self.server("--workers", "1")
        job_id = s.submit(adiletta_job()).json()["id"]
        self.assertEqual(s.wait_finished(job_id)["state"], "succeeded")
        failed = s.submit(harness.long_job("to-cancel")).json()["id"]
        s.request("POST", "/v1/jobs/%s/cancel" % failed)
        s.wait_finished(failed)
        before = s.get("/v1/jobs/" + job_id)
        result = s.get("/v1/jobs/%s/result" % job_id)
        h5 = s.get("/v1/jobs/%s/result.h5" % job_id)
        orbit = s.get("/v1/jobs/%s/speeds/1/orbit?count=50" % job_id)
        self.assertEqual(s.stop(), 0)

        s2 = self.server("--workers", "1")
        after = s2.get("/v1/jobs/" + job_id)
        self.assertEqual(after.json(), before.json())
        self.assertEqual(after.headers["etag"], before.headers["etag"])
        self.assertEqual(s2.get("/v1/jobs/" + job_id,
                                headers={"If-None-Match": before.headers["etag"]}).status, 304)
        self.assertEqual(s2.get("/v1/jobs/%s/result" % job_id).body, result.body)
        h5_again = s2.get("/v1/jobs/%s/result.h5" % job_id)
        self.assertEqual(h5_again.body, h5.body)
        self.assertEqual(h5_again.headers["etag"], h5.headers["etag"])
        self.assertEqual(s2.get("/v1/jobs/%s/speeds/1/orbit?count=50" % job_id).body,
                         orbit.body)
        self.assertEqual(s2.job(failed)["state"], "cancelled")

    def test_killed_while_running_runs_again(self):
        s = self.server("--workers", "1")
        running = s.submit(harness.slow_job("interrupted")).json()["id"]
        behind = s.submit(adiletta_job("behind")).json()["id"]
        s.wait_for(running, ("running",))
        s.process.send_signal(signal.SIGKILL)
        s.process.wait(10)
        with store(s) as db:
            states = dict(db.execute("SELECT id, state FROM jobs").fetchall())
        self.assertEqual(states, {running: "running", behind: "queued"})

        s2 = self.server("--workers", "1")
        first = s2.wait_finished(running)
        self.assertEqual(first["state"], "succeeded", first)
        self.assertEqual(first["attempts"], 2)
        self.assertEqual(first["progress"]["speeds_done"], 4)
        second = s2.wait_finished(behind)
        self.assertEqual((second["state"], second["attempts"]), ("succeeded", 1))
        self.assertEqual(s2.get("/v1/jobs/%s/result.h5" % running).status, 200)
        self.assertIn("1 interrupted and queued again", s2.log_text())

    def test_unreadable_input_fails_with_a_reason(self):
        s = self.server("--workers", "1")
        running = s.submit(harness.long_job("corrupted")).json()["id"]
        s.wait_for(running, ("running",))
        s.process.send_signal(signal.SIGKILL)
        s.process.wait(10)
        with store(s) as db:  # as if the job format had changed under it
            db.execute("UPDATE jobs SET document = ? WHERE id = ?",
                       ('{"name": "corrupted", "scene": {}, "sweep": {"speeds_rpm": [1]}}',
                        running))
        s2 = self.server("--workers", "1")
        j = s2.wait_finished(running)
        self.assertEqual(j["state"], "failed")
        self.assertIn("can no longer be loaded", j["error"]["reason"])
        self.assertIn("/scene/name", {e["pointer"] for e in j["error"]["errors"]})

    def test_too_many_interruptions_fail(self):
        s = self.server("--workers", "1", "--max-attempts", "1")
        running = s.submit(harness.long_job("crashy")).json()["id"]
        s.wait_for(running, ("running",))
        s.process.send_signal(signal.SIGKILL)
        s.process.wait(10)
        s2 = self.server("--workers", "1", "--max-attempts", "1")
        j = s2.job(running)
        self.assertEqual(j["state"], "failed")
        self.assertIn("stopped", j["error"]["reason"])
        self.assertIn("max_attempts", j["error"]["reason"])

    def test_stale_files_are_removed(self):
        s = self.server("--workers", "1")
        job_id = s.submit(adiletta_job()).json()["id"]
        s.wait_finished(job_id)
        self.assertEqual(s.stop(), 0)
        jobs = os.path.join(s.data_dir, "jobs")
        stale = os.path.join(jobs, job_id, ".result.h5.tmp.123.0")
        orphan = os.path.join(jobs, "f" * 32)
        with open(stale, "w") as f:
            f.write("partial")
        os.makedirs(orphan)
        s2 = self.server("--workers", "1")
        self.assertFalse(os.path.exists(stale))
        self.assertFalse(os.path.exists(orphan))
        self.assertEqual(s2.get("/v1/jobs/%s/result.h5" % job_id).status, 200)

    def test_one_server_per_data_directory(self):
        self.server("--workers", "1")
        r = subprocess.run([harness.BINARY, "serve", "--listen", "127.0.0.1:0", "--data",
                            self.data_dir()], capture_output=True, timeout=30)
        self.assertEqual(r.returncode, 1, r)
        self.assertIn(b"in use by another rotordem serve", r.stderr)


if __name__ == "__main__":
    unittest.main(verbosity=2)
