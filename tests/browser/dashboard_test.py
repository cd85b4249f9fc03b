"""The dashboard in a real browser: headless Chromium (Debian's `chromium`) driven by
puppeteer-core (tests/browser/package-lock.json, installed into the build tree by the ctest
fixture browser_npm_ci) against a live `rotordem serve` with a finished and a running job.
dashboard_check.mjs does the browser side; the expectations are computed here and there from
the API's responses. Skipped (exit 77, with the reason printed) when chromium or the npm
packages are missing or chromium cannot start.

    dashboard_test.py NODE_MODULES_DIR SCREENSHOT.png
"""

import json
import os
import shutil
import subprocess
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                                "server"))
import harness  # noqa: E402

SKIP = 77
CHECK_TIMEOUT = 120  # [s] for the whole browser session


def skip(reason):
    print("SKIPPED: " + reason)
    sys.exit(SKIP)


def chromium_or_skip():
    path = os.environ.get("ROTORDEM_CHROMIUM") or shutil.which("chromium") or \
        shutil.which("chromium-browser")
    if not path:
        skip("chromium is not installed (scripts/install_deps.sh installs Debian's chromium)")
    try:
        r = subprocess.run([path, "--headless", "--no-sandbox", "--disable-gpu",
                            "--dump-dom", "about:blank"], capture_output=True, timeout=60)
    except (OSError, subprocess.TimeoutExpired) as e:
        skip("chromium cannot run here: %s" % e)
    if r.returncode != 0:
        skip("chromium cannot run here (exit %d): %s" % (r.returncode, r.stderr[-300:]))
    return path


def finite_points(speed, coordinate="x"):
    section = speed["poincare"].get(speed["observed_element"])
    return sum(1 for v in (section or {}).get(coordinate, []) if v is not None)


def main():
    node_modules, screenshot = sys.argv[1], sys.argv[2]
    chromium = chromium_or_skip()
    node = shutil.which("node")
    if not node:
        skip("node is not installed (scripts/install_deps.sh installs Debian's nodejs)")
    if not os.path.isdir(os.path.join(node_modules, "puppeteer-core")):
        skip("puppeteer-core is not installed in %s (the fixture's npm ci failed?)" % node_modules)

    import tempfile
    tmp = tempfile.mkdtemp(prefix="rotordem-browser-test-")
    server = harness.Server(os.path.join(tmp, "data"), "--workers", "2", "--threads-per-job", "1")
    try:
        server.start()
        page = server.get("/")
        if page.status != 200:
            skip("this rotordem was built without its dashboard: " + page.body.decode()[:300])
        # No orbit kept (as the bundled sweep): a click runs that speed again as a job of its
        # own that keeps it, which is the path a new user's first click takes.
        finished = harness.adiletta_job(name="finished sweep",
                                        speeds=[3000.0 + 500.0 * i for i in range(8)], orbit=())
        finished_id = server.submit(finished).json()["id"]
        done = server.wait_finished(finished_id, timeout=180)
        assert done["state"] == "succeeded", done
        running_id = server.submit(harness.slow_job(name="running sweep", speeds=40,
                                                    revolutions=600)).json()["id"]
        deadline = time.monotonic() + 120
        while server.job(running_id)["progress"]["speeds_done"] < 2:
            assert time.monotonic() < deadline, "the running job finished no speed"
            time.sleep(0.1)

        speeds = server.get("/v1/jobs/%s/speeds?since=0&view=bifurcation" % finished_id).json()
        assert speeds["complete"], speeds
        by_index = {s["index"]: s for s in speeds["speeds"]}
        click = len(by_index) // 2
        invalid = dict(finished)
        invalid["sweep"] = {"speeds_rpm": [3000.0, -1.0], "start": "sideways"}
        invalid["colour"] = "blue"
        invalid_text = json.dumps(invalid, indent=2)
        problem = server.submit(invalid_text).json()
        pointers = [e["pointer"] for e in problem["errors"]]
        assert len(pointers) >= 2, problem
        config = {
            "url": server.base,
            "chromium": chromium,
            "finished": {"id": finished_id, "speeds": len(by_index),
                         "points": sum(finite_points(s) for s in by_index.values()),
                         "click_index": click, "points_at_click": finite_points(by_index[click])},
            "running": {"id": running_id},
            "invalid": {"document": invalid_text, "pointers": pointers},
            "screenshot": os.path.abspath(screenshot),
        }
        with open(os.path.join(tmp, "config.json"), "w") as f:
            json.dump(config, f)
        env = dict(os.environ, NODE_PATH=node_modules)
        script = os.path.join(os.path.dirname(os.path.abspath(__file__)), "dashboard_check.mjs")
        # The script imports puppeteer-core: run it from a copy beside node_modules.
        local = os.path.join(os.path.dirname(node_modules), "dashboard_check.mjs")
        shutil.copyfile(script, local)
        r = subprocess.run([node, local, os.path.join(tmp, "config.json")], env=env,
                           timeout=CHECK_TIMEOUT)
        server.request("POST", "/v1/jobs/%s/cancel" % running_id)
        return r.returncode
    finally:
        server.kill()
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
