"""Fault tests against a real server (issue 10): a nesting bomb is rejected in linear time, a
job that needs far more steps than estimated cancels within a second and ends on its step
budget, graceful drains do not use the crash budget, kill -9 mid-job leaves nothing corrupt, a
full or read-only data directory gives clear errors and no crash (readiness says so), damaged
or deleted result files are never served as 200, many idle connections do not starve /livez."""

import http.client
import json
import os
import resource
import shutil
import signal
import socket
import sqlite3
import subprocess
import threading
import time
import unittest

import harness
from harness import ServerTest, adiletta_job

# The bomb of issue 10 (400000 '[') against a valid JSON text of the same size, in one run:
# rejection must be linear, so the bomb may cost at most this many times the normal body.
BOMB_LENGTH = 400000
MAX_TIME_RATIO = 5.0
CANCEL_SECONDS = 1.0   # a cancelled job is `cancelled` within this (plus the poll interval)


def median(values):
    values = sorted(values)
    return values[len(values) // 2]


def timed(fn, repeats=3):
    times = []
    for _ in range(repeats):
        start = time.monotonic()
        fn()
        times.append(time.monotonic() - start)
    return median(times)


def same_size_normal_body(length):
    """A valid JSON array of `length` bytes ([0,0,...,0]): parsed whole, then rejected by
    load_job as not an object."""
    items = (length - 1) // 2
    text = "[" + ",".join(["0"] * items) + "]"
    return (text + " " * (length - len(text))).encode()


def runaway_job(name="runaway", speeds=2):
    """Issue 10's uncancellable job: a small valid scene, one free disk (no support, no
    bearing) under a huge gravity, with a drive. Estimated in milliseconds; the dt vs dt/2
    pilot of the automatic (RK4) step refines it towards 1e7 steps per revolution."""
    scene = {
        "name": "falling_disk",
        "elements": [
            {"name": "rotor", "shape": "disk", "mass": 1.0, "radius": 0.05,
             "polar_inertia": 0.00125, "spin": "driven", "support": {"kind": "free"}},
        ],
        "unbalances": [{"element": "rotor", "mass": 0.01, "eccentricity": 0.001,
                        "phase": 0.0}],
        "gravity": [0.0, -1.0e20],
        "drive": {"speed_rpm": 3000.0},
    }
    return {"name": name, "scene": scene,
            "sweep": {"speeds_rpm": [3000.0 + 10.0 * i for i in range(speeds)], "start": "cold",
                      "direction": "up"},
            "run": {"revolutions": 20, "transient": "fixed", "discard_revolutions": 5},
            "numerics": {"integrator": "automatic",
                         "outputs": {"poincare_elements": ["rotor"]}},
            "analysis": {"element": "rotor", "lyapunov": False}}


def store_path(server):
    return os.path.join(server.data_dir, "rotordem.sqlite3")


def integrity(server):
    with sqlite3.connect(store_path(server)) as db:
        return db.execute("PRAGMA integrity_check").fetchone()[0]


def can_mount_tmpfs(directory):
    """Mounts a 40 MiB tmpfs at `directory`; returns None or the reason it cannot."""
    if os.geteuid() != 0:
        return "not root: cannot mount a tmpfs"
    if shutil.which("mount") is None:
        return "no mount command"
    os.makedirs(directory, exist_ok=True)
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=40m", "tmpfs", directory],
                       capture_output=True, timeout=30)
    if r.returncode != 0:
        return "mount -t tmpfs failed: " + r.stderr.decode(errors="replace").strip()
    return None


def unmount(directory):
    subprocess.run(["umount", "-l", directory], capture_output=True, timeout=30)


def fill(directory, leave_bytes):
    """Fills the file system of `directory` up to `leave_bytes` free; returns the filler."""
    path = os.path.join(directory, "filler")
    st = os.statvfs(directory)
    free = st.f_bavail * st.f_frsize
    with open(path, "wb") as f:
        remaining = free - leave_bytes
        chunk = b"\0" * (1 << 20)
        while remaining > 0:
            n = min(remaining, len(chunk))
            f.write(chunk[:n])
            remaining -= n
    return path


def wait_ready(server, want, timeout=10.0):
    deadline = time.monotonic() + timeout
    while True:
        r = server.get("/readyz")
        if (r.status == 200) == want or time.monotonic() > deadline:
            return r
        time.sleep(0.2)


def big_output_job(name="big"):
    """A small job whose result file is several MiB (orbits of every moving element)."""
    return adiletta_job(name=name, speeds=(3000.0, 3100.0, 3200.0), revolutions=200,
                        orbit=("journal_left", "journal_right", "rotor"),
                        poincare=("journal_left",), contacts=True)


class NestingBombTest(ServerTest):
    def test_bomb_is_rejected_in_linear_time(self):
        s = self.server("--workers", "1")
        bomb = b"[" * BOMB_LENGTH
        normal = same_size_normal_body(BOMB_LENGTH)
        self.assertEqual(len(normal), len(bomb))

        p = self.assertProblem(s.submit(bomb), 400, "malformed-json")
        self.assertIn("nested deeper than 64 levels", p["detail"])
        self.assertEqual(p["offset"], 64)
        self.assertEqual(p["errors"][0]["pointer"], "")
        self.assertProblem(s.submit(normal), 422, "invalid-job")

        t_bomb = timed(lambda: s.submit(bomb, headers={"Content-Type": "application/json"}))
        t_normal = timed(lambda: s.submit(normal, headers={"Content-Type": "application/json"}))
        print("bomb %.4f s, normal body of the same size %.4f s (ratio %.2f)" %
              (t_bomb, t_normal, t_bomb / t_normal))
        self.assertLess(t_bomb, MAX_TIME_RATIO * t_normal)

        # Two bombs at once do not stall the other endpoints.
        errors = []

        def send():
            try:
                s.submit(bomb)
            except Exception as e:  # noqa: BLE001 - reported below
                errors.append(e)
        threads = [threading.Thread(target=send) for _ in range(2)]
        for t in threads:
            t.start()
        self.assertEqual(s.get("/livez", timeout=10).status, 200)
        for t in threads:
            t.join(60)
        self.assertEqual(errors, [])

    def test_cli_validate_is_linear(self):
        bomb_path = os.path.join(self.tmp, "bomb.json")
        normal_path = os.path.join(self.tmp, "normal.json")
        with open(bomb_path, "wb") as f:
            f.write(b"[" * 200000)
        with open(normal_path, "wb") as f:
            f.write(same_size_normal_body(200000))

        def validate(path):
            return subprocess.run([harness.BINARY, "validate", path], capture_output=True,
                                  timeout=120)
        r = validate(bomb_path)
        self.assertEqual(r.returncode, 1, r)
        self.assertIn(b"nested deeper than 64 levels (at byte offset 64)", r.stderr)
        self.assertEqual(validate(normal_path).returncode, 1)
        t_bomb = timed(lambda: validate(bomb_path))
        t_normal = timed(lambda: validate(normal_path))
        print("validate: bomb %.4f s, normal %.4f s" % (t_bomb, t_normal))
        self.assertLess(t_bomb, MAX_TIME_RATIO * t_normal)


class RunawayJobTest(ServerTest):
    def test_cancel_within_a_second(self):
        s = self.server("--workers", "1")
        r = s.submit(runaway_job(speeds=40))  # each speed ends on its step budget in ~1 s
        self.assertEqual(r.status, 202, r)
        job_id = r.json()["id"]
        s.wait_for(job_id, ("running",))
        time.sleep(0.5)  # inside the pilot
        start = time.monotonic()
        c = s.request("POST", "/v1/jobs/%s/cancel" % job_id)
        self.assertIn(c.status, (200, 202), c)
        j = s.wait_finished(job_id, timeout=30)
        elapsed = time.monotonic() - start
        print("cancelled after %.3f s" % elapsed)
        self.assertEqual(j["state"], "cancelled", j)
        self.assertLess(elapsed, CANCEL_SECONDS + 0.5)

    def test_drain_is_not_held_up(self):
        s = self.server("--workers", "1", "--drain-grace", "1")
        job_id = s.submit(runaway_job(speeds=40)).json()["id"]
        s.wait_for(job_id, ("running",))
        time.sleep(0.5)
        start = time.monotonic()
        self.assertEqual(s.stop(signal.SIGTERM, timeout=30), 0)
        elapsed = time.monotonic() - start
        print("drained in %.3f s (grace 1 s)" % elapsed)
        self.assertLess(elapsed, 6.0)
        with sqlite3.connect(store_path(s)) as db:
            self.assertEqual(db.execute("SELECT state FROM jobs WHERE id = ?",
                                        (job_id,)).fetchone()[0], "queued")

    def test_step_budget_ends_the_run(self):
        s = self.server("--workers", "1")
        job_id = s.submit(runaway_job()).json()["id"]
        j = s.wait_finished(job_id, timeout=60)
        self.assertEqual(j["state"], "succeeded", j)
        summary = s.get("/v1/jobs/%s/result" % job_id).json()
        text = json.dumps(summary)
        self.assertIn("diverged", text)
        self.assertIn("step budget", text)


class CrashBudgetTest(ServerTest):
    def test_drains_do_not_use_the_crash_budget(self):
        args = ("--workers", "1", "--drain-grace", "0.2", "--max-attempts", "3")
        s = self.server(*args)
        job_id = s.submit(harness.long_job("drained")).json()["id"]
        s.wait_for(job_id, ("running",))
        self.assertEqual(s.stop(signal.SIGTERM), 0)            # drain 1
        s = self.server(*args)
        s.wait_for(job_id, ("running",))
        self.assertEqual(s.stop(signal.SIGTERM), 0)            # drain 2
        s = self.server(*args)
        s.wait_for(job_id, ("running",))
        s.process.send_signal(signal.SIGKILL)                  # crash 1
        s.process.wait(10)
        s = self.server(*args)
        j = s.wait_for(job_id, ("running", "failed"))
        self.assertEqual(j["state"], "running", j)
        self.assertEqual(j["attempts"], 4, j)
        self.assertEqual(integrity(s), "ok")


class KillTest(ServerTest):
    def test_kill_mid_job_and_restart(self):
        s = self.server("--workers", "1")
        job_id = s.submit(harness.slow_job("killed")).json()["id"]
        s.wait_for(job_id, ("running",))
        time.sleep(0.3)
        s.process.send_signal(signal.SIGKILL)
        s.process.wait(10)
        self.assertEqual(integrity(s), "ok")
        s2 = self.server("--workers", "1")
        j = s2.wait_finished(job_id)
        self.assertEqual(j["state"], "succeeded", j)
        self.assertEqual(j["attempts"], 2)
        self.assertEqual(s2.get("/v1/jobs/%s/result.h5" % job_id).status, 200)
        self.assertEqual(s2.stop(), 0)
        self.assertEqual(integrity(s2), "ok")


class DiskTest(ServerTest):
    def setUp(self):
        super().setUp()
        self.disk = os.path.join(self.tmp, "disk")
        reason = can_mount_tmpfs(self.disk)
        if reason:
            print("SKIP (disk faults):", reason)
            self.skipTest(reason)

    def tearDown(self):
        for s in self.servers:
            s.kill()
        unmount(self.disk)
        super().tearDown()

    def disk_server(self, *args):
        s = harness.Server(os.path.join(self.disk, "data"), "--workers", "1", *args)
        s.log_path = os.path.join(self.tmp, "disk-server.log")
        self.servers.append(s)
        return s.start()

    def test_full_disk(self):
        s = self.disk_server()
        # Ready on the fresh disk (polled: once seen 503 right after start in a full parallel
        # ctest run on a loaded machine, 200 in every run alone; the body says which check).
        r = wait_ready(s, True)
        self.assertEqual(r.status, 200, r.body)
        filler = fill(self.disk, 1 << 20)  # 1 MiB left
        r = wait_ready(s, False)
        p = self.assertProblem(r, 503, "not-ready")
        self.assertFalse(p["checks"]["data_dir_writable"], p)
        self.assertIn("bytes free", p["detail"])
        self.assertNotIn(self.tmp, p["detail"])

        job_id = s.submit(big_output_job()).json()["id"]
        j = s.wait_finished(job_id)
        self.assertEqual(j["state"], "failed", j)
        self.assertIn("No space left on device", j["error"]["reason"])
        self.assertNotIn(self.tmp, json.dumps(j))
        self.assertIn("DATA/jobs/", j["error"]["reason"])
        self.assertEqual(s.get("/v1/jobs/%s/result.h5" % job_id).status, 409)

        # The CLI: exit 4 with the reason, no crash.
        for cmd in ([harness.BINARY, "simulate", os.path.join(harness.EXAMPLES, "adiletta_rig.json"),
                     "--rpm", "3000", "--revolutions", "300", "--out",
                     os.path.join(self.disk, "run.h5")],
                    [harness.BINARY, "sweep", os.path.join(self.tmp, "big.json"), "--quiet",
                     "--out", os.path.join(self.disk, "sweep.h5")]):
            with open(os.path.join(self.tmp, "big.json"), "w") as f:
                json.dump(big_output_job(), f)
            r = subprocess.run(cmd, capture_output=True, timeout=120)
            self.assertEqual(r.returncode, 4, (cmd[1], r.returncode, r.stderr[-2000:]))
            self.assertIn(b"No space left on device", r.stderr)

        os.remove(filler)
        self.assertEqual(wait_ready(s, True).status, 200)
        again = s.submit(adiletta_job("after")).json()["id"]
        self.assertEqual(s.wait_finished(again)["state"], "succeeded")
        # No crash at exit after the failed write (it was SIGSEGV in H5close).
        self.assertEqual(s.stop(), 0)
        self.assertNotIn("Segmentation", s.log_text())

    def read_only(self, directory):
        """`directory` read-only from now on: a read-only bind mount over itself (a remount of
        the tmpfs would be refused while the server holds the store open for writing)."""
        for args in (["mount", "--bind", directory, directory],
                     ["mount", "-o", "remount,bind,ro", directory]):
            r = subprocess.run(args, capture_output=True, timeout=30)
            self.assertEqual(r.returncode, 0, r)

    def test_read_only_data_directory(self):
        s = self.disk_server()
        done = s.submit(adiletta_job("before")).json()["id"]
        self.assertEqual(s.wait_finished(done)["state"], "succeeded")
        jobs = os.path.join(s.data_dir, "jobs")
        self.read_only(jobs)
        try:
            p = self.assertProblem(wait_ready(s, False), 503, "not-ready")
            self.assertIn("read-only", p["detail"])
            # Finished results are still served; a job that cannot write fails with the reason.
            self.assertEqual(s.get("/v1/jobs/%s/result.h5" % done).status, 200)
            job_id = s.submit(adiletta_job("refused")).json()["id"]
            j = s.wait_finished(job_id)
            self.assertEqual(j["state"], "failed", j)
            self.assertIn("Read-only file system", j["error"]["reason"])
            self.assertNotIn(self.tmp, json.dumps(j))
            self.assertTrue(s.alive())
        finally:
            unmount(jobs)
        self.assertEqual(wait_ready(s, True).status, 200)
        self.assertEqual(s.stop(), 0)
        # Starting on a read-only data directory: exit 1 with a message.
        self.read_only(s.data_dir)
        try:
            start = subprocess.run([harness.BINARY, "serve", "--listen", "127.0.0.1:0", "--data",
                                    s.data_dir], capture_output=True, timeout=30,
                                   stdin=subprocess.DEVNULL)
        finally:
            unmount(s.data_dir)
        self.assertEqual(start.returncode, 1, start)
        self.assertIn(b"Read-only file system", start.stderr)


class DamagedResultTest(ServerTest):
    def test_damaged_or_deleted_results_are_not_served(self):
        s = self.server("--workers", "1")
        job_id = s.submit(adiletta_job("damaged")).json()["id"]
        self.assertEqual(s.wait_finished(job_id)["state"], "succeeded")
        directory = os.path.join(s.data_dir, "jobs", job_id)
        h5 = os.path.join(directory, "result.h5")
        summary = os.path.join(directory, "summary.json")
        with open(h5, "rb") as f:
            original = f.read()
        paths = ["/result.h5", "/speeds/0/orbit?count=10"]

        def check(what, suffixes):
            for suffix in suffixes:
                r = s.get("/v1/jobs/%s%s" % (job_id, suffix))
                p = self.assertProblem(r, 500, "internal-error")
                self.assertIn(what, p["detail"])
                self.assertNotIn(self.tmp, p["detail"])

        with open(h5, "wb") as f:   # truncated
            f.write(original[:len(original) // 2])
        check("truncated", paths)
        with open(h5, "wb") as f:   # same size, signature destroyed
            f.write(b"\0" * 8 + original[8:])
        check("HDF5 signature", paths)
        os.remove(h5)
        check("missing", paths)
        with open(h5, "wb") as f:
            f.write(original)
        self.assertEqual(s.get("/v1/jobs/%s/result.h5" % job_id).status, 200)

        with open(summary, "w") as f:
            f.write('{"speeds": [')
        check("not a JSON object", ["/result"])


class ConnectionCapTest(ServerTest):
    DESCRIPTORS = 256   # the server's limit: a cap of (256 - 64) / 2 = 96 connections
    IDLE = 300

    def test_idle_connections_do_not_starve_livez(self):
        soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
        if hard != resource.RLIM_INFINITY and hard < self.IDLE + 64:
            self.skipTest("the descriptor limit %d is too low for %d sockets" % (hard, self.IDLE))
        resource.setrlimit(resource.RLIMIT_NOFILE, (self.DESCRIPTORS, hard))
        try:
            s = self.server("--workers", "1", "--idle-timeout", "120")
        finally:
            resource.setrlimit(resource.RLIMIT_NOFILE, (soft, hard))
        if soft < self.IDLE + 64:
            resource.setrlimit(resource.RLIMIT_NOFILE, (min(hard, 4096), hard))
        self.assertIn("at most 96 connections", s.log_text())
        idle = []
        try:
            for _ in range(self.IDLE):
                c = socket.create_connection(("127.0.0.1", s.port), timeout=10)
                idle.append(c)
            time.sleep(0.5)
            start = time.monotonic()
            r = s.get("/livez", timeout=10)
            print("GET /livez with %d idle connections: %.3f s" % (self.IDLE, time.monotonic() - start))
            self.assertEqual(r.status, 200)
            self.assertEqual(s.get("/readyz", timeout=10).status, 200)
            # The oldest idle ones were closed to make room.
            idle[0].settimeout(5)
            self.assertEqual(idle[0].recv(100), b"")
        finally:
            for c in idle:
                c.close()
        self.assertEqual(s.stop(), 0)


if __name__ == "__main__":
    unittest.main(verbosity=2)
