"""Processes for the broker tests and the scaling benchmark: a real redis-server on a free
loopback port, `rotordem serve --broker` and `rotordem worker`s, each killed in a finally.

Also the bit-for-bit comparison of two result files (HDF5 datasets and attributes, and the
summary JSON), ignoring only what a run cannot repeat: wall times (as scripts/golden/compare.py
does) and, in the JSON texts stored inside the HDF5 file (`/sweep/analysis_json`), the same
keys after parsing.
"""

import json
import os
import shutil
import signal
import socket
import subprocess
import time

import harness

REDIS_SERVER = shutil.which("redis-server") or "/usr/bin/redis-server"
SKIP = ("wall", "elapsed", "created", "version", "timestamp", "host", "build", "cpu_seconds",
        "duration")


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def redis_command(port, *args, timeout=2.0):
    """One command over RESP on a fresh connection; returns the raw reply text."""
    with socket.create_connection(("127.0.0.1", port), timeout=timeout) as s:
        out = "*%d\r\n" % len(args) + "".join("$%d\r\n%s\r\n" % (len(a.encode()), a) for a in args)
        s.sendall(out.encode())
        return s.recv(65536).decode(errors="replace")


class Redis:
    """A redis-server without persistence (a restart comes back empty: the hardest case for
    "nothing lost")."""

    def __init__(self, directory, port=None):
        self.directory = directory
        self.port = port or free_port()
        self.process = None
        self.log_path = os.path.join(directory, "redis-%d.log" % self.port)

    def start(self, timeout=10.0):
        self.process = subprocess.Popen(
            [REDIS_SERVER, "--port", str(self.port), "--bind", "127.0.0.1", "--save", "",
             "--appendonly", "no", "--dir", self.directory, "--logfile", self.log_path],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, stdin=subprocess.DEVNULL)
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            try:
                if "PONG" in redis_command(self.port, "PING"):
                    return self
            except OSError:
                pass
            time.sleep(0.05)
        self.kill()
        raise AssertionError("redis-server did not answer on port %d" % self.port)

    @property
    def url(self):
        return "redis://127.0.0.1:%d/0" % self.port

    def kill(self):
        if self.process is not None and self.process.poll() is None:
            self.process.kill()
            self.process.wait(10)


class Worker:
    def __init__(self, directory, name, redis_url, api_url, *args, token=None):
        self.name = name
        self.log_path = os.path.join(directory, "worker-%s.log" % name)
        self.args = [harness.BINARY, "worker", "--broker", redis_url, "--api", api_url,
                     "--name", name] + list(args)
        self.env = dict(os.environ)
        if token:
            self.env["ROTORDEM_TOKEN"] = token
        self.process = None

    def start(self):
        self.log = open(self.log_path, "ab")
        self.process = subprocess.Popen(self.args, stdout=self.log, stderr=self.log,
                                        stdin=subprocess.DEVNULL, env=self.env)
        return self

    def log_text(self):
        with open(self.log_path, errors="replace") as f:
            return f.read()

    def alive(self):
        return self.process is not None and self.process.poll() is None

    def kill(self, sig=signal.SIGKILL):
        if self.alive():
            self.process.send_signal(sig)
            self.process.wait(30)
        if getattr(self, "log", None):
            self.log.close()


def wait_until(predicate, timeout, what):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return
        time.sleep(0.05)
    raise AssertionError("timed out after %.0f s waiting for %s" % (timeout, what))


def skip(name):
    n = name.lower()
    return any(s in n for s in SKIP)


def compare_values(path, a, b, fails):
    if isinstance(a, dict) and isinstance(b, dict):
        for k in set(a) | set(b):
            if skip(k):
                continue
            if k not in a or k not in b:
                fails.append("key %s/%s only in one" % (path, k))
            else:
                compare_values("%s/%s" % (path, k), a[k], b[k], fails)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            fails.append("length %s: %d vs %d" % (path, len(a), len(b)))
        else:
            for i, (x, y) in enumerate(zip(a, b)):
                compare_values("%s[%d]" % (path, i), x, y, fails)
    elif type(a) is not type(b) or a != b:
        # Exact: a float that differs in its last bit differs here.
        fails.append("value %s: %r vs %r" % (path, a, b))


def compare_hdf5(file_a, file_b):
    """Every group, dataset and attribute of A equal to B's, bit for bit (NaN == NaN). Returns
    the list of differences (empty: identical)."""
    import h5py
    import numpy as np
    fails = []

    def same_array(a, b):
        a, b = np.asarray(a), np.asarray(b)
        if a.dtype != b.dtype or a.shape != b.shape:
            return False
        if a.dtype.kind == "f":
            return a.tobytes() == b.tobytes()  # bit for bit, NaN payloads included
        return np.array_equal(a, b)

    def attrs(path, oa, ob):
        for k in set(oa.attrs) | set(ob.attrs):
            if skip(k):
                continue
            if k not in oa.attrs or k not in ob.attrs:
                fails.append("attribute %s@%s only in one" % (path, k))
            elif not same_array(oa.attrs[k], ob.attrs[k]):
                fails.append("attribute %s@%s: %r vs %r" % (path, k, oa.attrs[k], ob.attrs[k]))

    def walk(path, ga, gb):
        attrs(path, ga, gb)
        for k in set(ga) | set(gb):
            p = "%s/%s" % (path, k)
            if k not in ga or k not in gb:
                fails.append("%s only in one file" % p)
                continue
            oa, ob = ga[k], gb[k]
            if isinstance(oa, h5py.Group):
                walk(p, oa, ob)
                continue
            attrs(p, oa, ob)
            da, db = oa[()], ob[()]
            if p.endswith("analysis_json"):
                # One JSON text per speed, with the run's wall time inside: parsed, wall skipped.
                if len(da) != len(db):
                    fails.append("%s: %d vs %d texts" % (p, len(da), len(db)))
                    continue
                for i, (x, y) in enumerate(zip(da, db)):
                    compare_values("%s[%d]" % (p, i), json.loads(x), json.loads(y), fails)
            elif isinstance(da, bytes):
                if da != db:
                    fails.append("%s: text differs" % p)
            elif not same_array(da, db):
                fails.append("%s: data differs" % p)

    with h5py.File(file_a, "r") as fa, h5py.File(file_b, "r") as fb:
        walk("", fa, fb)
    return fails


def compare_json(a, b):
    fails = []
    compare_values("", a, b, fails)
    return fails
