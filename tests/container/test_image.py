"""container_image: the image built by container_build, run the way deploy/README.md says.

A named volume on /data, a tokens file mounted read-only as the secret, the port published on
loopback only, the root filesystem read-only with a tmpfs /tmp, every capability dropped (as
deploy/compose.yaml and deploy/k8s run it). The test waits until the image's own HEALTHCHECK
passes (`podman healthcheck run`), runs a small job through the published port, then
  1. restarts the container (SIGTERM: the server drains and exits 0, then starts again) and
  2. replaces it by a new container on the same volume,
and each time finds the job, its summary and its HDF5 file again, byte for byte.
"""

import hashlib
import json
import os
import shutil
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import podman_harness as ph  # noqa: E402


def run_container(name, volume, tokens_path):
    ph.podman("run", "-d", "--name", name, *ph.ULIMITS,
              "-p", "127.0.0.1::8080",
              "-v", volume + ":/data",
              "-v", tokens_path + ":/run/secrets/rotordem_tokens:ro",
              "--read-only", "--tmpfs", "/tmp", "--cap-drop", "ALL",
              "--security-opt", "no-new-privileges",
              "--stop-timeout", str(ph.STOP_TIMEOUT),
              ph.IMAGE, "--tokens", "/run/secrets/rotordem_tokens", "--workers", "1")


def fetch_all(api, job_id):
    status, _, summary = api.request("GET", "/v1/jobs/%s/result?view=summary" % job_id)
    assert status == 200, (status, summary[:1000])
    status, headers, h5 = api.request("GET", "/v1/jobs/%s/result.h5" % job_id, timeout=60.0)
    assert status == 200, (status, h5[:1000])
    assert h5[:8] == b"\x89HDF\r\n\x1a\n", h5[:16]
    return summary, hashlib.sha256(h5).hexdigest(), len(h5)


def check_again(api, job_id, expected, what):
    status, _, body = api.request("GET", "/v1/jobs/" + job_id)
    assert status == 200, (what, status, body[:1000])
    job = json.loads(body)
    assert job["state"] == "succeeded", (what, job)
    again = fetch_all(api, job_id)
    assert again == expected, "%s: the result changed (%s != %s)" % (what, again[1:], expected[1:])
    ph.log("%s: job %s succeeded, summary and result.h5 (%d bytes, sha256 %s) unchanged"
           % (what, job_id, expected[2], expected[1][:16]))


def main():
    ph.check_can_run()
    ph.require_image()
    tag = "rotordem-ctest-%d" % os.getpid()
    name, volume = tag, tag + "-data"
    tmp = tempfile.mkdtemp(prefix="rotordem-container-test-")
    ok = False
    try:
        tokens_path, tokens = ph.make_tokens(tmp)
        ph.podman("volume", "create", volume)
        t_start = time.monotonic()
        run_container(name, volume, tokens_path)
        took = ph.wait_healthy(name)
        ph.log("MEASURED start until the HEALTHCHECK passed: %.1f s (status %s)"
               % (took, ph.health_status(name)))
        assert ph.health_status(name) == "healthy", ph.health_status(name)
        user = ph.podman("exec", name, "id", "-u").stdout.strip()
        assert user == "10001", user

        api = ph.Api(ph.host_port(name, 8080), tokens["lab"])
        ready = api.wait_up()
        ph.log("readyz:", json.dumps(ready)[:300])
        # Listening on 0.0.0.0 inside: tokens are on, a request without one is refused.
        status, headers, _ = api.request("GET", "/v1/jobs", token=False)
        assert status == 401 and "bearer" in headers.get("www-authenticate", "").lower(), status

        t0 = time.monotonic()
        job_id = api.submit(ph.small_job())
        job = api.wait_finished(job_id)
        assert job["state"] == "succeeded", job
        ph.log("MEASURED small job (2 speeds) through the published port: %.1f s"
               % (time.monotonic() - t0))
        expected = fetch_all(api, job_id)
        summary = json.loads(expected[0])
        assert len(summary["speeds"]) == 2, summary.keys()

        # 1. Restart: SIGTERM (the server drains, exits 0), the same container starts again.
        t0 = time.monotonic()
        ph.podman("restart", "-t", str(ph.STOP_TIMEOUT), name, timeout=ph.STOP_TIMEOUT + 60)
        ph.wait_healthy(name)
        ph.log("MEASURED restart until the HEALTHCHECK passed: %.1f s" % (time.monotonic() - t0))
        api = ph.Api(ph.host_port(name, 8080), tokens["lab"])
        api.wait_up()
        check_again(api, job_id, expected, "after podman restart")

        # 2. A new container on the same volume (an upgrade, a lost node's volume re-attached).
        ph.podman("stop", "-t", str(ph.STOP_TIMEOUT), name, timeout=ph.STOP_TIMEOUT + 30)
        code = ph.podman("inspect", "--format", "{{.State.ExitCode}}", name).stdout.strip()
        assert code == "0", "the server did not exit 0 on SIGTERM: %s\n%s" % (
            code, ph.container_logs(name))
        ph.podman("rm", name)
        run_container(name, volume, tokens_path)
        ph.wait_healthy(name)
        api = ph.Api(ph.host_port(name, 8080), tokens["lab"])
        api.wait_up()
        check_again(api, job_id, expected, "in a new container on the same volume")
        ph.log("MEASURED container_image total: %.1f s" % (time.monotonic() - t_start))
        ok = True
    finally:
        if not ok:
            print(ph.container_logs(name))
        ph.podman("rm", "-f", "-t", "0", name, check=False)
        ph.podman("volume", "rm", "-f", volume, check=False)
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
