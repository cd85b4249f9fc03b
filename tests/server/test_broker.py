"""Scale-out through Redis Streams (server/http/broker.h, `rotordem worker`), for real: a
redis-server started on a free loopback port, one API node (`serve --broker`) and three worker
processes.

- The bundled Adiletta sweep cut to 50 speeds, split into 10 shards over 3 workers, gives a
  result.h5 and a summary identical bit for bit to a single-node run's (wall times aside).
- kill -9 of a worker in the middle of a shard: another worker claims it after the visibility
  timeout (XAUTOCLAIM), the job completes with every speed exactly once.
- Redis killed and restarted empty in the middle of a job: API node and workers reconnect, the
  API node publishes the shards that were lost, nothing is lost or doubled.
- A cancel reaches every worker running a shard of the job.
- A shard whose workers keep dying fails its job with the reason after --max-deliveries.
- Workers authenticate with a `worker`-scope token; other scopes may not post results.
"""

import hashlib
import json
import os
import re
import signal
import time
import unittest

import harness
from harness import ServerTest
import broker_harness as bh

try:
    import h5py  # noqa: F401
except ImportError:
    h5py = None

WORKER_TOKEN = "worker-token-for-tests-0123456789"
ADMIN_TOKEN = "admin-token-for-tests-0123456789"
READ_TOKEN = "read-token-for-tests-0123456789"
AUTH = {"Authorization": "Bearer " + ADMIN_TOKEN}
VISIBILITY = "3"  # [s] a killed worker's shard is claimed after this


def sweep_job(speeds=50):
    """The bundled sweep (api/examples/adiletta_sweep.json) with its first `speeds` speeds."""
    with open(os.path.join(harness.EXAMPLES, "adiletta_sweep.json")) as f:
        job = json.load(f)
    job["name"] = "broker-%d" % speeds
    job["sweep"] = {"speeds_rpm": [3000.0 + 10.0 * i for i in range(speeds)], "start": "cold",
                    "direction": "up"}
    return job


def slow_job(speeds, revolutions, name="slow"):
    """Fixed-step speeds of known cost (harness.slow_job: leapfrog, 1000 steps/rev)."""
    return harness.slow_job(name=name, speeds=speeds, revolutions=revolutions)


def sha(token):
    return hashlib.sha256(token.encode()).hexdigest()


class BrokerTest(ServerTest):
    def setUp(self):
        super().setUp()
        self.workers = []
        self.redis = None
        self.tokens = os.path.join(self.tmp, "tokens.json")
        with open(self.tokens, "w") as f:
            json.dump({"tokens": [
                {"name": "worker", "scopes": ["worker"], "sha256": sha(WORKER_TOKEN)},
                {"name": "admin", "scopes": ["admin"], "sha256": sha(ADMIN_TOKEN)},
                {"name": "reader", "scopes": ["read"], "sha256": sha(READ_TOKEN)}]}, f)

    def tearDown(self):
        for w in self.workers:
            w.kill()
        if self.redis:
            self.redis.kill()
        super().tearDown()

    def cluster(self, workers=3, shard_speeds=5, worker_args=()):
        self.redis = bh.Redis(self.tmp).start()
        api = self.server("--broker", self.redis.url, "--shard-speeds", str(shard_speeds),
                          "--workers", "1", "--tokens", self.tokens, data="api")
        for i in range(workers):
            self.add_worker(api, "w%d" % i, *worker_args)
        bh.wait_until(lambda: self.metric(api, "rotordem_workers") == workers, 30,
                      "%d worker heartbeats" % workers)
        return api

    def add_worker(self, api, name, *args):
        w = bh.Worker(self.tmp, name, self.redis.url, api.base, "--visibility-timeout",
                      VISIBILITY, "--heartbeat", "0.5", *args, token=WORKER_TOKEN).start()
        self.workers.append(w)
        return w

    def metric(self, api, name):
        r = api.get("/metrics", headers=AUTH)
        m = re.search(r"^%s (\S+)$" % name, r.body.decode(), re.M)
        return float(m.group(1)) if m else None

    def submit(self, api, job):
        r = api.submit(job, headers=AUTH)
        self.assertEqual(r.status, 202, r)
        return r.json()["id"]

    def wait(self, api, job_id, states=("succeeded", "failed", "cancelled"), timeout=120):
        deadline = time.monotonic() + timeout
        while True:
            job = api.request("GET", "/v1/jobs/" + job_id, headers=AUTH).json()
            if job["state"] in states:
                return job
            if time.monotonic() > deadline:
                raise AssertionError("job %s still %s\n%s\n%s" % (
                    job_id, job["state"], api.log_text()[-3000:],
                    "\n".join(w.log_text()[-1500:] for w in self.workers)))
            time.sleep(0.1)

    def fetch(self, api, job_id, name):
        path = os.path.join(self.tmp, name)
        r = api.request("GET", "/v1/jobs/%s/result.h5" % job_id, headers=AUTH)
        self.assertEqual(r.status, 200, r)
        with open(path, "wb") as f:
            f.write(r.body)
        summary = api.request("GET", "/v1/jobs/%s/result" % job_id, headers=AUTH).json()
        return path, summary

    def speeds_of(self, api, job_id):
        r = api.request("GET", "/v1/jobs/%s/result" % job_id, headers=AUTH).json()
        return [s["rpm"] for s in r["speeds"]]

    def shard_starts(self, worker):
        return len(re.findall(r": job \w+ shard \d+ \(", worker.log_text()))

    @staticmethod
    def strip_ids(summary):
        summary = dict(summary)
        summary.pop("job", None)
        summary.pop("links", None)
        summary["speeds"] = [{k: v for k, v in s.items() if k != "links"}
                             for s in summary["speeds"]]
        return summary

    # ---------------------------------------------------------------------------------------

    @unittest.skipIf(h5py is None, "python3-h5py is not installed")
    def test_merged_result_is_bit_for_bit_the_single_node_result(self):
        job = sweep_job(50)
        single = self.server("--workers", "1", data="single")
        ref_id = single.submit(job).json()["id"]
        api = self.cluster(workers=3, shard_speeds=5)
        job_id = self.submit(api, job)
        self.assertEqual(single.wait_finished(ref_id, timeout=120)["state"], "succeeded")
        done = self.wait(api, job_id)
        self.assertEqual(done["state"], "succeeded", done)
        ref_h5, ref_summary = self.fetch(single, ref_id, "single.h5")
        got_h5, got_summary = self.fetch(api, job_id, "merged.h5")
        self.assertEqual(bh.compare_hdf5(ref_h5, got_h5), [])
        self.assertEqual(bh.compare_json(self.strip_ids(ref_summary),
                                         self.strip_ids(got_summary)), [])
        # The shards really were spread: more than one worker ran some.
        busy = [w for w in self.workers if self.shard_starts(w) > 0]
        self.assertGreaterEqual(len(busy), 2, [w.log_text() for w in self.workers])
        # Partial results while running came from the shards: every speed once.
        speeds = api.request("GET", "/v1/jobs/%s/speeds" % job_id, headers=AUTH).json()
        self.assertEqual(sorted(s["index"] for s in speeds["speeds"]), list(range(50)))
        ready = api.get("/readyz").json()
        self.assertTrue(ready["broker"]["connected"], ready)
        self.assertEqual(ready["broker"]["workers"], 3, ready)
        self.assertEqual(self.metric(api, "rotordem_broker_stream_length"), 0)

    def test_worker_scope(self):
        api = self.cluster(workers=1)
        for token, status in ((READ_TOKEN, 403), (None, 401)):
            headers = {"Content-Type": "application/vnd.rotordem.shard"}
            if token:
                headers["Authorization"] = "Bearer " + token
            r = api.request("POST", "/v1/worker/jobs/%s/shards/0" % ("0" * 32), body=b"RDSH",
                            headers=headers)
            self.assertEqual(r.status, status, r)
        r = api.request("POST", "/v1/worker/jobs/%s/shards/0" % ("0" * 32), body=b"garbage",
                        headers={"Authorization": "Bearer " + WORKER_TOKEN,
                                 "Content-Type": "application/vnd.rotordem.shard"})
        self.assertProblem(r, 422, "invalid-shard-result")
        # Bad flags name the flag.
        import subprocess
        r = subprocess.run([harness.BINARY, "worker", "--broker", "http://x", "--api", api.base,
                            "--threads", "0"], capture_output=True, text=True, timeout=30)
        self.assertEqual(r.returncode, 2, r)
        self.assertIn("--broker must be redis://", r.stderr)
        self.assertIn("--threads must be", r.stderr)
        # The health check: the broker answers; a named worker's heartbeat is fresh or not.
        check = [harness.BINARY, "worker", "--check", "--broker", self.redis.url]
        self.assertEqual(subprocess.run(check, timeout=30).returncode, 0)
        self.assertEqual(subprocess.run(check + ["--name", "w0"], timeout=30).returncode, 0)
        self.assertEqual(subprocess.run(check + ["--name", "nobody"], capture_output=True,
                                        timeout=30).returncode, 1)

    def test_kill_9_mid_shard(self):
        api = self.cluster(workers=3, shard_speeds=2)
        job = slow_job(speeds=12, revolutions=2000)
        job_id = self.submit(api, job)
        # Kill the first worker that starts a shard, while it runs it.
        victim = None
        bh.wait_until(lambda: any(self.shard_starts(w) > 0 for w in self.workers), 60,
                      "a worker starting a shard")
        for w in self.workers:
            if self.shard_starts(w) > 0:
                victim = w
                break
        victim.kill(signal.SIGKILL)
        done = self.wait(api, job_id)
        self.assertEqual(done["state"], "succeeded", done)
        self.assertEqual(self.speeds_of(api, job_id), job["sweep"]["speeds_rpm"])
        claims = sum(w.log_text().count("claimed shard") for w in self.workers if w is not victim)
        self.assertGreaterEqual(claims, 1, "no worker claimed the killed worker's shard")
        speeds = api.request("GET", "/v1/jobs/%s/speeds" % job_id, headers=AUTH).json()
        self.assertEqual(sorted(s["index"] for s in speeds["speeds"]), list(range(12)))
        self.assertEqual(self.metric(api, "rotordem_broker_pending"), 0)

    def test_redis_restart_loses_nothing(self):
        api = self.cluster(workers=3, shard_speeds=2)
        job = slow_job(speeds=12, revolutions=2000)
        job_id = self.submit(api, job)
        bh.wait_until(lambda: sum(self.shard_starts(w) for w in self.workers) >= 2, 60,
                      "shards started")
        port = self.redis.port
        self.redis.kill()
        time.sleep(1.5)
        ready = api.get("/readyz").json()
        self.assertFalse(ready["broker"]["connected"], ready)
        self.redis = bh.Redis(self.tmp, port=port).start()  # empty: no persistence
        done = self.wait(api, job_id)
        self.assertEqual(done["state"], "succeeded", done)
        self.assertEqual(self.speeds_of(api, job_id), job["sweep"]["speeds_rpm"])
        bh.wait_until(lambda: self.metric(api, "rotordem_workers") == 3, 20,
                      "the workers' heartbeats after the restart")
        self.assertEqual(self.metric(api, "rotordem_broker_connected"), 1)

    def test_cancel_reaches_every_worker(self):
        api = self.cluster(workers=3, shard_speeds=1)
        job_id = self.submit(api, slow_job(speeds=6, revolutions=20000, name="long"))
        bh.wait_until(lambda: all(self.shard_starts(w) > 0 for w in self.workers), 60,
                      "every worker running a shard")
        started = time.monotonic()
        r = api.request("POST", "/v1/jobs/%s/cancel" % job_id, headers=AUTH)
        self.assertEqual(r.status, 202, r)
        done = self.wait(api, job_id, timeout=30)
        self.assertEqual(done["state"], "cancelled", done)
        self.assertLess(time.monotonic() - started, 20)
        for w in self.workers:
            self.assertIn("cancelled while running", w.log_text(), w.name)
        self.assertEqual(self.metric(api, "rotordem_broker_stream_length"), 0)

    def test_poison_shard_fails_after_max_deliveries(self):
        api = self.cluster(workers=0, shard_speeds=12)
        job_id = self.submit(api, slow_job(speeds=2, revolutions=20000, name="poison"))
        first = self.add_worker(api, "p0", "--max-deliveries", "1")
        bh.wait_until(lambda: self.shard_starts(first) > 0, 60, "the worker running the shard")
        first.kill(signal.SIGKILL)
        self.add_worker(api, "p1", "--max-deliveries", "1")  # claims it: delivery 2 > 1
        done = self.wait(api, job_id, timeout=60)
        self.assertEqual(done["state"], "failed", done)
        self.assertIn("delivered 2 times", done["error"]["reason"])


if __name__ == "__main__":
    if not os.path.exists(bh.REDIS_SERVER):
        print("skipped: no redis-server (Debian's redis-server; scripts/install_deps.sh)")
        raise SystemExit(77)
    unittest.main(verbosity=2)
