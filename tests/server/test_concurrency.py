"""Many clients at once: 50 concurrent submissions give 50 distinct jobs, none lost or doubled,
all run; Idempotency-Key under concurrency gives exactly one job."""

import json
import statistics
import threading
import time
import unittest

from harness import ServerTest, adiletta_job

SUBMISSIONS = 50
SAME_KEY_CLIENTS = 10


def tiny_job(name):
    return adiletta_job(name=name, speeds=(3000.0,), revolutions=5, orbit=(), contacts=False)


def concurrently(n, work):
    """Runs work(i) on n threads released together; returns the results in order of i."""
    results = [None] * n
    barrier = threading.Barrier(n)

    def run(i):
        barrier.wait(30)
        try:
            results[i] = work(i)
        except Exception as e:  # reported by the caller's assertions
            results[i] = e

    threads = [threading.Thread(target=run, args=(i,)) for i in range(n)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(120)
    return results


class ConcurrencyTest(ServerTest):
    def test_concurrent_submissions(self):
        s = self.server("--workers", "2", "--queue-size", str(SUBMISSIONS + 10),
                        "--handler-threads", "4", "--io-threads", "2")

        def submit(i):
            start = time.monotonic()
            r = s.submit(tiny_job("c%02d" % i))
            return r, time.monotonic() - start

        results = concurrently(SUBMISSIONS, submit)
        for r in results:
            self.assertIsInstance(r, tuple, r)
        statuses = [r.status for r, _ in results]
        self.assertEqual(statuses, [202] * SUBMISSIONS, [r for r, _ in results if r.status != 202])
        ids = [r.json()["id"] for r, _ in results]
        self.assertEqual(len(set(ids)), SUBMISSIONS, "duplicated job ids")
        self.assertEqual({r.json()["name"] for r, _ in results},
                         {"c%02d" % i for i in range(SUBMISSIONS)})
        latencies = sorted(t for _, t in results)
        print("submission latency under %d concurrent clients: median %.1f ms, max %.1f ms" % (
            SUBMISSIONS, 1e3 * statistics.median(latencies), 1e3 * latencies[-1]))

        listed = s.get("/v1/jobs?limit=500").json()["jobs"]
        self.assertEqual(sorted(j["id"] for j in listed), sorted(ids))
        for job_id in ids:
            self.assertEqual(s.wait_finished(job_id)["state"], "succeeded", job_id)
        # Each ran exactly once.
        self.assertEqual({s.job(i)["attempts"] for i in ids}, {1})

    def test_idempotency_key(self):
        s = self.server("--workers", "1")
        job = tiny_job("idem")
        body = json.dumps(job)

        def submit(_):
            return s.request("POST", "/v1/jobs", body=body,
                             headers={"Content-Type": "application/json",
                                      "Idempotency-Key": "key-1"})

        results = concurrently(SAME_KEY_CLIENTS, submit)
        statuses = sorted(r.status for r in results)
        self.assertEqual(statuses, [200] * (SAME_KEY_CLIENTS - 1) + [202], results)
        ids = {r.json()["id"] for r in results}
        self.assertEqual(len(ids), 1, ids)
        (job_id,) = ids
        replays = [r for r in results if r.status == 200]
        self.assertTrue(all(r.headers["idempotent-replayed"] == "true" for r in replays))
        self.assertTrue(all(r.headers["location"] == "/v1/jobs/" + job_id for r in results))
        self.assertEqual(s.job(job_id)["idempotency_key"], "key-1")

        # The same document, formatted differently, is the same body.
        pretty = s.request("POST", "/v1/jobs", body=json.dumps(job, indent=4),
                           headers={"Content-Type": "application/json",
                                    "Idempotency-Key": "key-1"})
        self.assertEqual((pretty.status, pretty.json()["id"]), (200, job_id))
        # Another body with the same key is refused; another key is another job.
        other = dict(job, name="other")
        p = self.assertProblem(s.submit(other, headers={"Idempotency-Key": "key-1"}), 422,
                               "idempotency-key-reused")
        self.assertEqual(p["job"], "/v1/jobs/" + job_id)
        fresh = s.submit(other, headers={"Idempotency-Key": "key-2"})
        self.assertEqual(fresh.status, 202)
        self.assertNotEqual(fresh.json()["id"], job_id)
        self.assertEqual(len(s.get("/v1/jobs").json()["jobs"]), 2)

        # After the job finished, the key still names it.
        s.wait_finished(job_id)
        late = s.submit(job, headers={"Idempotency-Key": "key-1"})
        self.assertEqual((late.status, late.json()["state"]), (200, "succeeded"))


if __name__ == "__main__":
    unittest.main(verbosity=2)
