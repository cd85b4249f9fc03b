"""Test harness for `rotordem serve`: a real server process on an ephemeral loopback port.

Every test starts its own server (`--listen 127.0.0.1:0`, the bound port is read from the
"listening on http://..." line on stdout) with its own data directory, talks to it with real
clients (http.client, curl, h5py) and kills it in a finally. Each wait is bounded.

The binary comes from $ROTORDEM_BIN (set by tests/server/CMakeLists.txt).
"""

import http.client
import json
import os
import shutil
import signal
import subprocess
import tempfile
import threading
import time
import unittest

SOURCE_DIR = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
EXAMPLES = os.path.join(SOURCE_DIR, "api", "examples")
BINARY = os.environ.get("ROTORDEM_BIN", os.path.join(SOURCE_DIR, "build", "server", "rotordem"))

START_TIMEOUT = 20.0   # [s] until the server prints its address
STOP_TIMEOUT = 30.0    # [s] until a signalled server exits
JOB_TIMEOUT = 90.0     # [s] until a small job finishes


def adiletta_job(name="small", speeds=(3000.0, 3500.0), revolutions=50, discard=10,
                 orbit=("journal_left",), poincare=("journal_left", "rotor"), contacts=True):
    """The bundled Adiletta sweep (api/examples/adiletta_sweep.json), cut down: a few speeds,
    few revolutions, a fixed transient and no Lyapunov exponent, so that it runs in about a
    second per speed on one core."""
    with open(os.path.join(EXAMPLES, "adiletta_sweep.json")) as f:
        job = json.load(f)
    job["name"] = name
    job["sweep"] = {"speeds_rpm": list(speeds), "start": "cold", "direction": "up"}
    job["run"] = {"revolutions": revolutions, "transient": "fixed",
                  "discard_revolutions": discard}
    job["numerics"]["outputs"] = {"orbit_elements": list(orbit),
                                  "poincare_elements": list(poincare),
                                  "contact_forces": contacts}
    job["analysis"] = {"element": "journal_left", "lyapunov": False}
    return job


def slow_job(name="slow", speeds=4, revolutions=1000, steps_per_revolution=1000):
    """A job whose cost is pinned by a fixed step (leapfrog, steps_per_revolution): 4 speeds of
    1000 revolutions are 4e6 steps, about 2 s on one core of the CI machine."""
    job = adiletta_job(name=name, speeds=[3000.0 + 10.0 * i for i in range(speeds)],
                       revolutions=revolutions, orbit=(), poincare=("journal_left",),
                       contacts=False)
    job["numerics"]["integrator"] = "leapfrog"
    job["numerics"]["steps_per_revolution"] = steps_per_revolution
    return job


def long_job(name="long"):
    """A job of about a minute (1e8 steps): it is cancelled, drained or killed, never awaited."""
    return slow_job(name=name, speeds=20, revolutions=5000)


class Response:
    def __init__(self, status, headers, body):
        self.status = status
        self.headers = {k.lower(): v for k, v in headers}
        self.body = body

    def json(self):
        return json.loads(self.body)

    def __repr__(self):
        return "Response(%d, %r, %r)" % (self.status, self.headers, self.body[:400])


class Server:
    """One `rotordem serve` process."""

    def __init__(self, data_dir, *args, binary=BINARY):
        self.data_dir = data_dir
        self.args = list(args)
        self.binary = binary
        self.process = None
        self.port = None
        self.log_path = os.path.join(os.path.dirname(data_dir.rstrip("/")),
                                     os.path.basename(data_dir.rstrip("/")) + ".log")

    def start(self):
        self.log = open(self.log_path, "ab")
        self.process = subprocess.Popen(
            [self.binary, "serve", "--listen", "127.0.0.1:0", "--data", self.data_dir]
            + self.args, stdout=subprocess.PIPE, stderr=self.log, stdin=subprocess.DEVNULL)
        line = self._read_line(START_TIMEOUT)
        prefix = "rotordem serve: listening on http://"
        if not line.startswith(prefix):
            self.kill()
            raise AssertionError("server did not start: %r\n%s" % (line, self.log_text()))
        self.port = int(line[len(prefix):].rsplit(":", 1)[1])
        return self

    def _read_line(self, timeout):
        result = []
        reader = threading.Thread(target=lambda: result.append(self.process.stdout.readline()))
        reader.daemon = True
        reader.start()
        reader.join(timeout)
        if not result:
            return ""
        return result[0].decode(errors="replace").strip()

    def log_text(self):
        try:
            with open(self.log_path, errors="replace") as f:
                return f.read()
        except OSError:
            return ""

    @property
    def base(self):
        return "http://127.0.0.1:%d" % self.port

    def alive(self):
        return self.process is not None and self.process.poll() is None

    def send_signal(self, sig):
        self.process.send_signal(sig)

    def wait(self, timeout=STOP_TIMEOUT):
        return self.process.wait(timeout)

    def stop(self, sig=signal.SIGTERM, timeout=STOP_TIMEOUT):
        """Signals the server and returns its exit status."""
        self.process.send_signal(sig)
        return self.process.wait(timeout)

    def kill(self):
        if self.alive():
            self.process.kill()
            self.process.wait(10)
        if self.process is not None and self.process.stdout:
            self.process.stdout.close()
        if getattr(self, "log", None):
            self.log.close()

    def __enter__(self):
        return self.start()

    def __exit__(self, *exc):
        self.kill()

    # ---- HTTP ----

    def request(self, method, path, body=None, headers=None, timeout=30.0):
        conn = http.client.HTTPConnection("127.0.0.1", self.port, timeout=timeout)
        try:
            headers = dict(headers or {})
            if isinstance(body, (dict, list)):
                body = json.dumps(body).encode()
                headers.setdefault("Content-Type", "application/json")
            elif isinstance(body, str):
                body = body.encode()
            conn.request(method, path, body=body, headers=headers)
            r = conn.getresponse()
            return Response(r.status, r.getheaders(), r.read())
        finally:
            conn.close()

    def get(self, path, **kw):
        return self.request("GET", path, **kw)

    def submit(self, job, headers=None):
        # A job body is application/json (the server answers 415 to a body of any other type).
        headers = dict(headers or {})
        headers.setdefault("Content-Type", "application/json")
        return self.request("POST", "/v1/jobs", body=job, headers=headers)

    def job(self, job_id):
        r = self.get("/v1/jobs/" + job_id)
        assert r.status == 200, r
        return r.json()

    def wait_for(self, job_id, states, timeout=JOB_TIMEOUT):
        """Polls the job until its state is one of `states`; returns the job."""
        deadline = time.monotonic() + timeout
        while True:
            job = self.job(job_id)
            if job["state"] in states:
                return job
            if time.monotonic() > deadline:
                raise AssertionError("job %s still %s after %.0f s (wanted %s)\n%s" % (
                    job_id, job["state"], timeout, states, self.log_text()[-3000:]))
            time.sleep(0.05)

    def wait_finished(self, job_id, timeout=JOB_TIMEOUT):
        return self.wait_for(job_id, ("succeeded", "failed", "cancelled"), timeout)


class ServerTest(unittest.TestCase):
    """A test case with a temporary directory and servers that are always killed."""

    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="rotordem-server-test-")
        self.servers = []

    def tearDown(self):
        for s in self.servers:
            s.kill()
        if os.environ.get("ROTORDEM_TEST_KEEP"):
            print("kept", self.tmp)
        else:
            shutil.rmtree(self.tmp, ignore_errors=True)

    def data_dir(self, name="data"):
        return os.path.join(self.tmp, name)

    def server(self, *args, data="data"):
        s = Server(self.data_dir(data), *args)
        self.servers.append(s)
        return s.start()

    def assertProblem(self, r, status, slug):
        self.assertEqual(r.status, status, r)
        self.assertEqual(r.headers.get("content-type"), "application/problem+json", r)
        p = r.json()
        self.assertEqual(p["type"], "/v1/problems/" + slug, p)
        self.assertEqual(p["status"], status, p)
        self.assertTrue(p["title"], p)
        self.assertTrue(p["detail"], p)
        return p


class SharedServerTest(ServerTest):
    """One server for all the tests of the class (`server_args` are its flags); the tests must
    not depend on each other's jobs."""

    server_args = ()

    @classmethod
    def setUpClass(cls):
        cls.shared_dir = tempfile.mkdtemp(prefix="rotordem-server-test-")
        cls.shared = Server(os.path.join(cls.shared_dir, "data"), *cls.server_args).start()

    @classmethod
    def tearDownClass(cls):
        cls.shared.kill()
        shutil.rmtree(cls.shared_dir, ignore_errors=True)

    def setUp(self):
        super().setUp()
        self.s = self.shared
