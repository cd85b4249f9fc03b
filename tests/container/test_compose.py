"""container_compose: deploy/compose.yaml run by Debian's podman-compose (1.0.3) with 2 workers.

The image is the one container_build made (ROTORDEM_IMAGE); Redis is a local stand-in built
from Debian's redis-server (tests/container/redis.Dockerfile, passed as ROTORDEM_REDIS_IMAGE),
because no image registry is reachable here to pull the official image the file names. The test
copies compose.yaml and rotordem.json unchanged into a temporary project with fresh secrets,
brings it up (`ROTORDEM_WORKERS=2`: podman-compose 1.0.3 ignores `--scale`, see
deploy/README.md), waits until every service's own health check passes (`podman healthcheck
run`: podman-compose ignores depends_on conditions and podman runs health checks periodically
only under systemd), runs a small job through the API's published loopback port, checks that
both workers are counted and that the job ran on the workers, and takes everything down.
"""

import json
import os
import shutil
import socket
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import podman_harness as ph  # noqa: E402

REDIS_IMAGE = "localhost/rotordem-redis:ctest"
WORKERS = 2
SERVICES = ["redis", "api"] + ["worker"] * WORKERS


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def compose(project_dir, project, env, *args, timeout=300, check=True):
    cmd = ["podman-compose", "--no-ansi", "-p", project, "-f", "compose.yaml", *args]
    r = subprocess.run(cmd, cwd=project_dir, env=env, capture_output=True, text=True,
                       timeout=timeout)
    if check and r.returncode != 0:
        raise AssertionError("%s exited %d\n%s\n%s" % (" ".join(cmd), r.returncode,
                                                         r.stdout[-6000:], r.stderr[-6000:]))
    return r


def main():
    ph.check_can_run()
    ph.require_image()
    if shutil.which("podman-compose") is None:
        ph.skip("podman-compose is not installed (scripts/install_deps.sh installs it)")
    r = ph.podman("run", "--rm", *ph.ULIMITS, "--network", "none", "--entrypoint",
                  "/usr/local/bin/rotordem", ph.IMAGE, "worker", "--help", check=False)
    if r.returncode != 0:
        ph.skip("the image has no `rotordem worker` command (the broker is not in this build): "
                + (r.stdout + r.stderr).strip()[-300:])

    t0 = time.monotonic()
    ph.podman("build", "--network", "host", *ph.ULIMITS, "-t", REDIS_IMAGE, "-f",
              os.path.join(ph.SOURCE_DIR, "tests", "container", "redis.Dockerfile"),
              os.path.join(ph.SOURCE_DIR, "tests", "container"), timeout=900)
    ph.log("MEASURED redis stand-in image build: %.1f s" % (time.monotonic() - t0))

    tmp = tempfile.mkdtemp(prefix="rotordem-compose-test-")
    project = "rotordem-ctest-%d" % os.getpid()
    project_dir = os.path.join(tmp, "deploy")
    os.mkdir(project_dir)
    for name in ("compose.yaml", "rotordem.json"):
        shutil.copy(os.path.join(ph.SOURCE_DIR, "deploy", name), project_dir)
    tokens_path, tokens = ph.make_tokens(project_dir, worker=True)
    with open(os.path.join(project_dir, "worker_token"), "w") as f:
        f.write(tokens["worker"])
    os.chmod(os.path.join(project_dir, "worker_token"), 0o644)
    # The runc runtime for every podman call podman-compose makes (its --podman-args go after
    # the subcommand, where podman does not take --runtime).
    conf = os.path.join(tmp, "containers.conf")
    with open(conf, "w") as f:
        f.write('[engine]\nruntime = "runc"\n')
    port = free_port()
    env = dict(os.environ, CONTAINERS_CONF=conf, ROTORDEM_IMAGE=ph.IMAGE,
               ROTORDEM_REDIS_IMAGE=REDIS_IMAGE, ROTORDEM_API_PORT=str(port),
               ROTORDEM_WORKERS=str(WORKERS))
    containers = ["%s_%s_%d" % (project, s, n) for s, n in
                  [("redis", 1), ("api", 1)] + [("worker", i + 1) for i in range(WORKERS)]]
    ok = False
    try:
        t0 = time.monotonic()
        compose(project_dir, project, env, "up", "-d")
        for c in containers:
            took = ph.wait_healthy(c)
            ph.log("healthy: %s (%.1f s)" % (c, took))
        ph.log("MEASURED compose up until all %d health checks passed: %.1f s"
               % (len(containers), time.monotonic() - t0))
        running = ph.podman("ps", "--filter", "label=io.podman.compose.project=" + project,
                            "--format", "{{.Names}}").stdout.split()
        assert sorted(running) == sorted(containers), running

        api = ph.Api(port, tokens["lab"])
        ready = api.wait_up()
        ph.log("readyz:", json.dumps(ready)[:400])
        deadline = time.monotonic() + ph.HEALTH_TIMEOUT
        while ready.get("broker", {}).get("workers") != WORKERS:
            assert time.monotonic() < deadline, "readyz never counted %d workers: %s" % (
                WORKERS, ready)
            time.sleep(1.0)
            ready = api.wait_up()
        assert ready["broker"]["connected"] is True, ready

        t0 = time.monotonic()
        job_id = api.submit(ph.small_job("compose"))
        job = api.wait_finished(job_id)
        assert job["state"] == "succeeded", job
        ph.log("MEASURED small job (2 speeds) through compose: %.1f s" % (time.monotonic() - t0))
        status, _, body = api.request("GET", "/v1/jobs/%s/result?view=summary" % job_id)
        assert status == 200, (status, body[:1000])
        assert len(json.loads(body)["speeds"]) == 2
        status, _, h5 = api.request("GET", "/v1/jobs/%s/result.h5" % job_id, timeout=60.0)
        assert status == 200 and h5[:8] == b"\x89HDF\r\n\x1a\n", (status, h5[:16])
        # The shards ran on the workers: their logs name the job.
        worked = [c for c in containers if "worker" in c
                  and job_id in (ph.podman("logs", c, check=False).stdout
                                 + ph.podman("logs", c, check=False).stderr)]
        ph.log("workers whose logs name the job:", worked)
        assert worked, "no worker's log names job %s" % job_id
        ok = True
    finally:
        if not ok:
            for c in containers:
                print(ph.container_logs(c))
        t0 = time.monotonic()
        r = compose(project_dir, project, env, "down", "-v", check=False, timeout=300)
        if r.returncode != 0:
            print(r.stdout[-3000:], r.stderr[-3000:])
        ph.log("compose down: %.1f s" % (time.monotonic() - t0))
        for c in containers:
            ph.podman("rm", "-f", "-t", "0", c, check=False)
        for v in ("rotordem-data", "redis-data"):
            ph.podman("volume", "rm", "-f", "%s_%s" % (project, v), check=False)
        ph.podman("network", "rm", "-f", project + "_default", check=False)
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
