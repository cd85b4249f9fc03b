"""container_build: the Debian base images (made once, cached) and the project's Dockerfile built
with podman into localhost/rotordem:ctest, the fixture of container_image and container_compose.
Prints MEASURED lines: the base images (debootstrap when not cached), the image build (cold: every
package downloaded and the server compiled; warm: podman's layer cache and the ccache mount)."""

import os
import shutil
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import podman_harness as ph  # noqa: E402


def main():
    ph.check_can_run()
    base = os.path.join(ph.SOURCE_DIR, "tests", "container", "base_images.sh")
    if shutil.which("debootstrap") is None and not (
            ph.image_exists("docker.io/library/debian:bookworm")
            and ph.image_exists("docker.io/library/debian:bookworm-slim")):
        ph.skip("the Debian base images are missing and debootstrap is not installed "
                "(scripts/install_deps.sh installs it)")
    ph.timed("base images (tests/container/base_images.sh)", subprocess.run,
             ["bash", base], check=True, timeout=1200)

    old = ph.podman("image", "inspect", "--format", "{{.Id}}", ph.IMAGE, check=False)
    old_id = old.stdout.strip() if old.returncode == 0 else ""
    t0 = time.monotonic()
    r = subprocess.run(
        # --format docker: podman's default OCI image format has no HEALTHCHECK (podman drops
        # it with a warning, and `podman healthcheck run` then finds none).
        ["podman", *ph.RUNTIME, "build", "--format", "docker", "--network", "host", *ph.ULIMITS,
         "--layers",
         "-t", ph.IMAGE, "-f", os.path.join(ph.SOURCE_DIR, "Dockerfile"), ph.SOURCE_DIR],
        capture_output=True, text=True, timeout=ph.BUILD_TIMEOUT)
    elapsed = time.monotonic() - t0
    if r.returncode != 0:
        print(r.stdout[-8000:], r.stderr[-8000:])
        raise SystemExit("podman build failed (%d) after %.0f s" % (r.returncode, elapsed))
    # Which steps podman's layer cache answered, and the ccache mount's hit rate.
    for line in (r.stdout + r.stderr).splitlines():
        text = line.strip()
        if text.startswith(("Hits:", "Misses:", "Cacheable calls:")):
            ph.log("ccache (build stage):", text)
        elif text.startswith("STEP ") or text.startswith("--> Using cache"):
            ph.log("  " + text[:110])
    ph.log("MEASURED image build (podman build of the Dockerfile): %.1f s" % elapsed)
    new_id = ph.podman("image", "inspect", "--format", "{{.Id}}", ph.IMAGE).stdout.strip()
    size = ph.podman("image", "inspect", "--format", "{{.Size}}", ph.IMAGE).stdout.strip()
    ph.log("image %s %s, %.0f MB" % (ph.IMAGE, new_id[:12], int(size) / 1e6))
    if old_id and old_id != new_id:
        # The previous build's final image (its layers shared with the new one stay).
        ph.podman("rmi", old_id, check=False)

    # The image's contract: an unprivileged user, the HEALTHCHECK and the entrypoint.
    user = ph.podman("image", "inspect", "--format", "{{.Config.User}}", ph.IMAGE).stdout.strip()
    assert user == "rotordem:rotordem", user
    health = ph.podman("image", "inspect", "--format", "{{json .HealthCheck}}",
                       ph.IMAGE).stdout.strip()
    assert "healthcheck" in health, "the image has no HEALTHCHECK: %s" % health
    r = ph.podman("run", "--rm", *ph.ULIMITS, "--network", "none", "--entrypoint",
                  "/usr/local/bin/rotordem", ph.IMAGE, "--help", check=False)
    assert r.returncode == 0 and "healthcheck" in (r.stdout + r.stderr), (r.returncode, r.stdout,
                                                                      r.stderr)


if __name__ == "__main__":
    main()
