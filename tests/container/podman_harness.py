"""Helpers for the container tests: Debian's podman with the recipe that works on these machines.

No Docker engine and no image registry are reachable here; podman builds and runs the project's
Dockerfile once the Debian base images exist locally (tests/container/base_images.sh makes them
with debootstrap). The recipe (/work/shared/notes/containers.md, deploy/README.md):
  - the runc runtime (crun fails on this kernel's hybrid cgroups),
  - explicit ulimits (podman's defaults exceed the machine's hard limits: setrlimit fails),
  - the host network for builds (apt inside RUN).

Every test exits 77 (ctest SKIP_RETURN_CODE) with the reason on stdout when it cannot run:
the tests are opt-in (ROTORDEM_CONTAINER_TESTS=1, their cold cost is minutes of a 2-core machine),
podman missing or unable to run a container. Every wait is bounded; containers, volumes and
networks a test makes are removed in a finally.
"""

import hashlib
import http.client
import json
import os
import secrets
import shutil
import subprocess
import sys
import time

SOURCE_DIR = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
IMAGE = os.environ.get("ROTORDEM_CONTAINER_IMAGE", "localhost/rotordem:ctest")
SKIP = 77

RUNTIME = ["--runtime", "runc"]
ULIMITS = ["--ulimit", "nofile=1024:1024", "--ulimit", "nproc=4096:4096"]

BUILD_TIMEOUT = 3600.0   # [s] a cold image build (every package downloaded, the server compiled)
HEALTH_TIMEOUT = 90.0    # [s] until the image's HEALTHCHECK passes after a start
JOB_TIMEOUT = 180.0      # [s] a two-speed job (about a second a speed) on a loaded machine
STOP_TIMEOUT = 40        # [s] drain_grace 30 s + 5 s of requests, as in deploy/README.md


def log(*args):
    print(*args, flush=True)


def skip(reason):
    log("SKIPPED: " + reason)
    sys.exit(SKIP)


def check_can_run():
    """Exits 77 with the reason unless the tests were asked for and podman can run here."""
    if os.environ.get("ROTORDEM_CONTAINER_TESTS") != "1":
        skip("the container tests are opt-in: set ROTORDEM_CONTAINER_TESTS=1 (they build the "
             "Dockerfile with podman; cold, with the Debian base images made by debootstrap, "
             "that is many minutes of a 2-core machine; the measured costs are in "
             "deploy/README.md, \"Containers built and run for real\")")
    if shutil.which("podman") is None:
        skip("podman is not installed (scripts/install_deps.sh installs podman, runc, "
             "debootstrap and podman-compose)")
    if os.geteuid() != 0:
        skip("the recipe runs rootful podman (run as root); rootless podman needs subuid "
             "ranges and was not tried on these machines")
    r = subprocess.run(["podman", *RUNTIME, "info", "--format", "{{.Host.OCIRuntime.Name}}"],
                       capture_output=True, text=True, timeout=60)
    if r.returncode != 0:
        skip("podman cannot run here: " + (r.stderr.strip() or r.stdout.strip())[-500:])


def podman(*args, timeout=120, check=True, capture=True, runtime=True):
    cmd = ["podman", *(RUNTIME if runtime else []), *args]
    r = subprocess.run(cmd, capture_output=capture, text=True, timeout=timeout)
    if check and r.returncode != 0:
        raise AssertionError("%s exited %d\n%s\n%s" % (
            " ".join(cmd), r.returncode, r.stdout[-4000:] if capture else "",
            r.stderr[-4000:] if capture else ""))
    return r


def image_exists(name=IMAGE):
    return podman("image", "exists", name, check=False).returncode == 0


def require_image():
    if not image_exists():
        skip("the image %s does not exist: the test container_build failed or was skipped"
             % IMAGE)


def make_tokens(directory, worker=False):
    """A tokens file (hashes only, readable by the container's uid 10001) and the tokens: "lab"
    (read, submit) and, with `worker`, "worker" (the workers' scope of `serve --broker`)."""
    names = {"lab": ["read", "submit"]}
    if worker:
        names["worker"] = ["worker"]
    tokens = {name: secrets.token_urlsafe(24) for name in names}
    doc = {"tokens": [{"name": name, "scopes": scopes,
                       "sha256": hashlib.sha256(tokens[name].encode()).hexdigest()}
                      for name, scopes in names.items()]}
    path = os.path.join(directory, "tokens.json")
    with open(path, "w") as f:
        json.dump(doc, f)
    os.chmod(path, 0o644)
    return path, tokens


def small_job(name="container"):
    """The bundled Adiletta sweep cut to two speeds of 50 revolutions (about a second a speed),
    as tests/server/harness.py's adiletta_job."""
    with open(os.path.join(SOURCE_DIR, "api", "examples", "adiletta_sweep.json")) as f:
        job = json.load(f)
    job["name"] = name
    job["sweep"] = {"speeds_rpm": [3000.0, 3500.0], "start": "cold", "direction": "up"}
    job["run"] = {"revolutions": 50, "transient": "fixed", "discard_revolutions": 10}
    job["numerics"]["outputs"] = {"orbit_elements": ["journal_left"],
                                  "poincare_elements": ["journal_left", "rotor"],
                                  "contact_forces": True}
    job["analysis"] = {"element": "journal_left", "lyapunov": False}
    return job


class Api:
    """HTTP/1.1 to a published port on loopback."""

    def __init__(self, port, token=None):
        self.port = port
        self.token = token

    def request(self, method, path, body=None, token=True, timeout=30.0):
        conn = http.client.HTTPConnection("127.0.0.1", self.port, timeout=timeout)
        try:
            headers = {}
            if token and self.token:
                headers["Authorization"] = "Bearer " + self.token
            if body is not None:
                body = json.dumps(body).encode()
                headers["Content-Type"] = "application/json"
            conn.request(method, path, body=body, headers=headers)
            r = conn.getresponse()
            return r.status, dict((k.lower(), v) for k, v in r.getheaders()), r.read()
        finally:
            conn.close()

    def wait_up(self, timeout=HEALTH_TIMEOUT):
        deadline = time.monotonic() + timeout
        last = None
        while time.monotonic() < deadline:
            try:
                status, _, body = self.request("GET", "/readyz", token=False, timeout=5.0)
                if status == 200:
                    return json.loads(body)
                last = "%d %s" % (status, body[:300])
            except OSError as e:
                last = repr(e)
            time.sleep(0.5)
        raise AssertionError("GET /readyz on 127.0.0.1:%d not 200 after %.0f s: %s"
                             % (self.port, timeout, last))

    def submit(self, job):
        status, headers, body = self.request("POST", "/v1/jobs", body=job)
        assert status == 202, (status, body[:2000])
        return json.loads(body)["id"]

    def wait_finished(self, job_id, timeout=JOB_TIMEOUT):
        deadline = time.monotonic() + timeout
        while True:
            status, _, body = self.request("GET", "/v1/jobs/" + job_id)
            assert status == 200, (status, body[:2000])
            job = json.loads(body)
            if job["state"] in ("succeeded", "failed", "cancelled"):
                return job
            if time.monotonic() > deadline:
                raise AssertionError("job %s still %s after %.0f s: %s"
                                     % (job_id, job["state"], timeout, job))
            time.sleep(0.25)


def wait_healthy(container, timeout=HEALTH_TIMEOUT):
    """Runs the image's own HEALTHCHECK (`podman healthcheck run`) until it passes; returns the
    seconds it took. Podman runs it periodically only from systemd timers, which containers
    started outside systemd do not get, so the test runs it itself."""
    t0 = time.monotonic()
    last = None
    while time.monotonic() - t0 < timeout:
        r = podman("healthcheck", "run", container, check=False, timeout=30)
        if r.returncode == 0:
            return time.monotonic() - t0
        last = (r.stdout + r.stderr).strip()
        time.sleep(1.0)
    raise AssertionError("the HEALTHCHECK of %s did not pass within %.0f s: %s\n%s" % (
        container, timeout, last, container_logs(container)))


def health_status(container):
    r = podman("inspect", "--format", "{{.State.Health.Status}}", container, check=False)
    return r.stdout.strip()


def host_port(container, container_port):
    """The loopback port podman published `container_port` on (`-p 127.0.0.1::PORT`)."""
    out = podman("port", container, "%d/tcp" % container_port).stdout.strip().splitlines()
    host, port = out[0].rsplit(":", 1)
    assert host == "127.0.0.1", out
    return int(port)


def container_logs(container):
    r = podman("logs", "--tail", "60", container, check=False)
    return "---- podman logs %s ----\n%s%s" % (container, r.stdout[-6000:], r.stderr[-6000:])


def timed(label, fn, *args, **kw):
    t0 = time.monotonic()
    out = fn(*args, **kw)
    log("MEASURED %s: %.1f s" % (label, time.monotonic() - t0))
    return out
