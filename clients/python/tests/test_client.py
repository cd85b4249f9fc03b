"""The Python client (clients/python) against a live `rotordem serve` on a free loopback port
(tests/server/harness.py starts and kills it), plus a scripted loopback HTTP server for what a
real server cannot be made to do on cue (a 503 with Retry-After, gzip, counting 304s).

Runs with unittest (or pytest). Needs $ROTORDEM_BIN (set by ctest) and numpy; the h5py and
xarray parts are skipped, with the reason, when the module is missing.
"""

import gzip
import http.server
import json
import os
import socketserver
import sys
import threading
import time
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE_DIR = os.path.dirname(os.path.dirname(os.path.dirname(HERE)))
sys.path.insert(0, os.path.join(SOURCE_DIR, "tests", "server"))
sys.path.insert(0, os.path.dirname(HERE))  # the package from the clone, not an installed one

import numpy as np  # noqa: E402

import harness  # noqa: E402
from harness import EXAMPLES, SharedServerTest, adiletta_job, long_job  # noqa: E402
import rotordem  # noqa: E402
from rotordem import ApiError, Client, JobFailed, Series  # noqa: E402

try:
    import h5py
except ImportError:
    h5py = None
try:
    import xarray
except ImportError:
    xarray = None

MAX_POINTS = 1500  # the server's cap per slice answer: the client must follow the pages


def rub_job():
    """The bundled rub sweep cut to two speeds and 40 recorded revolutions (a second)."""
    with open(os.path.join(EXAMPLES, "jeffcott_rub_sweep.json")) as f:
        job = json.load(f)
    job["name"] = "client-rub"
    job["sweep"] = {"speeds_rpm": [7639.4, 9549.3], "start": "cold", "direction": "up"}
    job["run"] = {"revolutions": 40, "transient": "fixed", "discard_revolutions": 40}
    job["analysis"] = {"element": "rotor", "lyapunov": False}
    return job


class LiveServerTest(SharedServerTest):
    server_args = ("--workers", "1", "--max-points", str(MAX_POINTS))

    @classmethod
    def setUpClass(cls):
        super().setUpClass()
        cls.client = Client(cls.shared.base)
        cls.rub = cls.client.submit(rub_job())
        cls.seen = []
        cls.rub.wait(progress=cls.seen.append, timeout=harness.JOB_TIMEOUT)

    def test_submit_wait_progress(self):
        self.assertEqual(self.rub.state, "succeeded")
        self.assertTrue(self.seen, "the progress callback was never called")
        self.assertEqual(self.seen[-1].state, "succeeded")
        self.assertEqual((self.seen[-1].speeds_done, self.seen[-1].speeds_total), (2, 2))
        self.assertEqual(self.seen[-1].fraction, 1.0)
        # Polls send If-None-Match: an unchanged job answers 304 and refresh() says so.
        self.assertFalse(self.rub.refresh())
        self.assertEqual(self.client.job(self.rub.id).state, "succeeded")

    def test_submit_from_a_path(self):
        path = os.path.join(self.tmp, "job.json")
        with open(path, "w") as f:
            json.dump(adiletta_job(name="from-path", speeds=(3000.0,), revolutions=20), f)
        job = self.client.submit(path).wait(timeout=harness.JOB_TIMEOUT)
        self.assertEqual(job.resource["name"], "from-path")
        self.assertEqual(len(job.result()["speeds"]), 1)

    def test_result_and_summary(self):
        result = self.rub.result()
        self.assertEqual([s["rpm"] for s in result["speeds"]], [7639.4, 9549.3])
        summary = self.rub.summary()  # view=summary where advertised, else the full result
        self.assertEqual([s["rpm"] for s in summary["speeds"]], [7639.4, 9549.3])
        self.assertEqual([s["regime"] for s in summary["speeds"]],
                         [s["regime"] for s in result["speeds"]])
        partial = self.rub.speeds(since=1)
        self.assertEqual([s["rpm"] for s in partial["speeds"]], [9549.3])

    def test_series_as_arrays_with_units_across_pages(self):
        orbit = self.rub.series(1, "orbit", element="rotor")
        self.assertIsInstance(orbit, Series)
        self.assertEqual(orbit.columns[:5], ["t", "x", "y", "vx", "vy"])
        self.assertEqual(orbit.units[:5], ["s", "m", "m", "m/s", "m/s"])
        self.assertEqual(orbit.unit("vx"), "m/s")
        self.assertEqual(orbit.speed_rpm, 9549.3)
        self.assertGreater(orbit.total, MAX_POINTS)  # so the answer was paged
        self.assertEqual(len(orbit), orbit.total)
        self.assertTrue(np.all(np.diff(orbit["t"]) > 0), "pages joined out of order")
        radius = np.hypot(orbit["x"], orbit["y"])
        self.assertGreater(radius.max(), 9.0e-5)  # full annular rub at the 0.1 mm clearance
        with self.assertRaises(KeyError):
            orbit["nope"]
        every = self.rub.series(1, "contact-forces")
        self.assertEqual(list(every), ["rotor:case"])
        forces = every["rotor:case"]
        self.assertEqual(forces.codes["phase"], ["separated", "stick", "slip"])
        self.assertEqual(forces.unit("normal_force"), "N")
        part = self.rub.series(1, "orbit", element="rotor", start=10, count=2000, stride=3)
        np.testing.assert_array_equal(part["x"], orbit["x"][10:10 + 3 * 2000:3])
        with self.assertRaises(ApiError) as e:
            self.rub.series(1, "orbit", element="no_such_element")
        self.assertEqual(e.exception.status, 404)
        with self.assertRaises(ValueError):
            self.rub.series(1, "spectrum")

    def test_download_resumes_with_range(self):
        path = os.path.join(self.tmp, "rub.h5")
        self.assertEqual(self.rub.download(path), path)
        with open(path, "rb") as f:
            whole = f.read()
        self.assertEqual(len(whole), self.rub.resource["result_bytes"])
        self.assertFalse(os.path.exists(path + ".part"))
        # An interrupted download: the first third on disk with its ETag.
        etag = self.client.request("GET", self.rub.path + "/result.h5",
                                   headers={"Range": "bytes=0-0"}, ok=(206,)).header("ETag")
        again = os.path.join(self.tmp, "again.h5")
        with open(again + ".part", "wb") as f:
            f.write(whole[:len(whole) // 3])
        with open(again + ".part.etag", "w") as f:
            f.write(etag)
        self.rub.download(again)
        with open(again, "rb") as f:
            self.assertEqual(f.read(), whole)
        # Only the rest is fetched: a marked prefix of the right length stays as it is.
        marked = os.path.join(self.tmp, "marked.h5")
        prefix = b"m" * (len(whole) // 2)
        with open(marked + ".part", "wb") as f:
            f.write(prefix)
        with open(marked + ".part.etag", "w") as f:
            f.write(etag)
        self.rub.download(marked)
        with open(marked, "rb") as f:
            self.assertEqual(f.read(), prefix + whole[len(prefix):])
        # A part file of another version of the file (other ETag): downloaded from the start.
        stale = os.path.join(self.tmp, "stale.h5")
        with open(stale + ".part", "wb") as f:
            f.write(b"x" * 1000)
        with open(stale + ".part.etag", "w") as f:
            f.write('"another-version"')
        self.rub.download(stale)
        with open(stale, "rb") as f:
            self.assertEqual(f.read(), whole)
        if h5py is None:
            self.skipTest("h5py is missing (Debian: python3-h5py): file contents not compared")
        orbit = self.rub.series(1, "orbit", element="rotor")
        with h5py.File(path, "r") as f:
            np.testing.assert_array_equal(f["runs/1/orbit/rotor/x"][()], orbit["x"])

    def test_study_job_kind(self):
        # A run-up job (the study kinds of api/study_job.h): submitted, awaited and read like a
        # sweep, its result the StudyResult, its HDF5 file the /runup group.
        with open(os.path.join(EXAMPLES, "adiletta_rig.json")) as f:
            scene = json.load(f)
        job = self.client.submit({"kind": "runup", "name": "client-runup", "scene": scene,
                                  "runup": {"from_rpm": 3000.0, "to_rpm": 3500.0,
                                            "rate_rpm_per_s": 2000.0, "settle_revolutions": 20}})
        job.wait(timeout=harness.JOB_TIMEOUT)
        result = job.result()
        self.assertEqual(result["kind"], "runup")
        speeds = result["runup"]["windows"]["speed_rpm"]
        self.assertTrue(3000.0 < speeds[0] < speeds[-1] < 3500.0)
        path = job.download(os.path.join(self.tmp, "runup.h5"))
        with h5py.File(path, "r") as f:
            self.assertEqual(f["runup/speed_rpm"].shape, (len(speeds),))
        with self.assertRaises(ApiError) as e:
            self.client.submit({"kind": "runup", "name": "bad", "scene": scene,
                                "runup": {"from_rpm": 3000.0, "to_rpm": 3500.0,
                                          "rate_rpm_per_s": -5.0}})
        self.assertIn("/runup/rate_rpm_per_s", e.exception.pointers)

    def test_invalid_job_raises_with_pointers(self):
        with open(os.path.join(EXAMPLES, "invalid", "job_sweep_step_zero.json")) as f:
            document = json.load(f)
        with self.assertRaises(ApiError) as e:
            self.client.submit(document)
        error = e.exception
        self.assertEqual((error.status, error.slug), (422, "invalid-job"))
        self.assertEqual(error.title, "Invalid job document")
        self.assertIn("/sweep/range_rpm/step", error.pointers)
        self.assertIn("/sweep/range_rpm/step", str(error))
        self.assertIn("must be > 0, got 0", str(error))
        with self.assertRaises(ApiError) as e:
            self.client.job("0123456789abcdef0123456789abcdef")
        self.assertEqual((e.exception.status, e.exception.slug), (404, "not-found"))

    def test_cancel_and_delete(self):
        job = self.client.submit(long_job(name="client-cancel"))
        with self.assertRaises(ApiError) as e:
            job.delete()  # not finished
        self.assertEqual(e.exception.status, 409)
        job.cancel()
        self.assertIn(job.state, ("cancelling", "cancelled"))
        with self.assertRaises(JobFailed) as failed:
            job.wait(timeout=60)
        self.assertEqual(failed.exception.job["state"], "cancelled")
        job.delete()
        with self.assertRaises(ApiError) as e:
            job.refresh()
        self.assertEqual(e.exception.status, 404)

    def test_example_script(self):
        import subprocess
        script = os.path.join(os.path.dirname(HERE), "examples", "sweep_example.py")
        r = subprocess.run([sys.executable, script, "--url", self.s.base, "--out", self.tmp],
                           capture_output=True, text=True, timeout=harness.JOB_TIMEOUT)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        self.assertIn("succeeded: 4/4 speeds", r.stdout)
        self.assertRegex(r.stdout, r"9549\.3 rpm  period-1 +max \|r\|/C = 1\.0")
        self.assertIn("HDF5: ", r.stdout)

    def test_jobs_listing(self):
        ids = [j.id for j in self.client.jobs(state="succeeded", limit=1)]
        self.assertIn(self.rub.id, ids)

    @unittest.skipIf(xarray is None, "xarray is missing (Debian: python3-xarray)")
    def test_to_xarray(self):
        ds = self.rub.to_xarray()
        self.assertEqual(dict(ds.sizes), {"speed_rpm": 2})
        self.assertEqual(ds["speed_rpm"].attrs["units"], "rpm")
        orbit = self.rub.series(0, "poincare", element="rotor").to_xarray()
        self.assertEqual(orbit["x"].dims, ("t",))
        self.assertEqual(orbit["x"].attrs["units"], "m")


class ScriptedHandler(http.server.BaseHTTPRequestHandler):
    """Answers from the class's `script`: a list of (status, headers, body) for successive
    requests; records each request's headers."""

    script = []
    seen = []

    def do_GET(self):  # noqa: N802 - http.server's naming
        self.__class__.seen.append(dict(self.headers))
        status, headers, body = self.__class__.script.pop(0)
        self.send_response(status)
        for k, v in headers.items():
            self.send_header(k, v)
        self.send_header("Content-Length", str(len(body)))
        self.end_headers()
        self.wfile.write(body)

    def log_message(self, *args):
        pass


class ScriptedServerTest(unittest.TestCase):
    def setUp(self):
        ScriptedHandler.script = []
        ScriptedHandler.seen = []
        self.httpd = socketserver.TCPServer(("127.0.0.1", 0), ScriptedHandler)
        self.thread = threading.Thread(target=self.httpd.serve_forever, daemon=True)
        self.thread.start()
        self.url = "http://127.0.0.1:%d" % self.httpd.server_address[1]

    def tearDown(self):
        self.httpd.shutdown()
        self.httpd.server_close()

    def job(self, state, done=0, etag='"1"'):
        body = json.dumps({"id": "j1", "state": state,
                           "progress": {"speeds_done": done, "speeds_total": 2,
                                        "fraction": done / 2}}).encode()
        return (200, {"Content-Type": "application/json", "ETag": etag}, body)

    def test_retry_after_is_honoured_and_polls_are_conditional(self):
        busy = (503, {"Content-Type": "application/problem+json", "Retry-After": "1"},
                json.dumps({"title": "Service unavailable", "status": 503,
                            "detail": "draining"}).encode())
        not_modified = (304, {"ETag": '"1"'}, b"")
        ScriptedHandler.script = [self.job("running", 1), busy, not_modified,
                                  self.job("succeeded", 2, '"2"')]
        client = Client(self.url, token="secret-token")
        job = rotordem.Job(client, "j1", {}, None)
        seen = []
        started = time.monotonic()
        job.wait(progress=seen.append, poll=0.1, timeout=20)
        self.assertGreaterEqual(time.monotonic() - started, 1.0)  # waited as told
        self.assertEqual([p.state for p in seen], ["running", "succeeded"])
        requests = ScriptedHandler.seen
        self.assertEqual(len(requests), 4)
        self.assertNotIn("If-None-Match", requests[0])
        self.assertEqual([r.get("If-None-Match") for r in requests[1:]], ['"1"'] * 3)
        self.assertTrue(all(r.get("Authorization") == "Bearer secret-token" for r in requests))

    def test_503_without_retries_raises_with_retry_after(self):
        ScriptedHandler.script = [(503, {"Content-Type": "application/problem+json",
                                         "Retry-After": "7"},
                                   json.dumps({"type": "/v1/problems/queue-full",
                                               "title": "Queue full", "status": 503,
                                               "detail": "64 jobs waiting"}).encode())]
        with self.assertRaises(ApiError) as e:
            Client(self.url, retries=0).get_json("/v1/jobs")
        self.assertEqual((e.exception.status, e.exception.retry_after), (503, 7.0))
        self.assertEqual(e.exception.slug, "queue-full")
        self.assertIn("64 jobs waiting", str(e.exception))

    def test_gzip_answers_are_decoded(self):
        body = gzip.compress(json.dumps({"speeds": [1, 2, 3]}).encode())
        ScriptedHandler.script = [(200, {"Content-Type": "application/json",
                                         "Content-Encoding": "gzip"}, body)]
        self.assertEqual(Client(self.url).get_json("/v1/jobs/x/result"), {"speeds": [1, 2, 3]})
        self.assertEqual(ScriptedHandler.seen[0].get("Accept-Encoding"), "gzip")

    def test_unreachable_server_is_a_clear_error(self):
        port = self.httpd.server_address[1]
        self.tearDown()
        with self.assertRaises(rotordem.RotordemError) as e:
            Client("http://127.0.0.1:%d" % port, timeout=2).get_json("/livez")
        self.assertIn("cannot reach", str(e.exception))
        self.setUp()


if __name__ == "__main__":
    unittest.main(verbosity=2)
