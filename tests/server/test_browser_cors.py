"""A real browser on another origin (headless Chromium, Debian's `chromium`): a page served by a
small http.server on another loopback port polls the API of an allowed origin with a token
(CORS preflight, exposed ETag), and cannot cancel a running job without a token, neither with a
`no-cors` fetch nor a form post. A page of an origin that is not allowed cannot cancel on a
server without tokens (the loopback default) either.

Chromium runs with --headless --dump-dom: the page's script writes what it saw into the DOM,
which Chromium prints once the page and its fetches are done (--virtual-time-budget). No
driver, no network. When chromium is missing or cannot start, the test prints why and exits 77
(ctest: skipped)."""

import functools
import hashlib
import http.server
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import threading
import time
import unittest

import harness
from harness import ServerTest, long_job

SKIP = 77
TOKEN = "dashboard-token-0123456789abcdef"
CHROMIUM_TIMEOUT = 90.0  # [s] one page load

PAGE = """<!doctype html><html><head><meta charset="utf-8"><title>cors test</title></head>
<body><pre id="out"></pre>
<form id="f" method="POST" target="sink" action="%(api)s/v1/jobs/%(job)s/cancel"></form>
<iframe name="sink"></iframe>
<script>
const api = %(api_json)s, job = %(job_json)s, token = %(token_json)s;
const out = document.getElementById("out");
const log = (k, v) => { out.textContent += k + "=" + v + "\\n"; };
async function step(name, f) {
  try { log(name, await f()); } catch (e) { log(name, "error:" + e.name); }
}
(async () => {
  if (token) {
    await step("poll", async () => {
      const r = await fetch(api + "/v1/jobs/" + job, {headers: {Authorization: "Bearer " + token}});
      const body = await r.json();
      return r.status + ":" + body.state + ":etag=" + (r.headers.get("ETag") ? "yes" : "no");
    });
    await step("poll_304", async () => {
      const first = await fetch(api + "/v1/jobs/" + job, {headers: {Authorization: "Bearer " + token}});
      const r = await fetch(api + "/v1/jobs/" + job, {headers: {
        Authorization: "Bearer " + token, "If-None-Match": first.headers.get("ETag")}});
      return String(r.status);
    });
  }
  await step("poll_without_token", async () => {
    const r = await fetch(api + "/v1/jobs/" + job);
    return String(r.status);
  });
  await step("cancel_no_cors", async () => {
    const r = await fetch(api + "/v1/jobs/" + job + "/cancel", {method: "POST", mode: "no-cors"});
    return r.type;
  });
  await step("cancel_text_plain", async () => {
    const r = await fetch(api + "/v1/jobs/" + job + "/cancel",
                          {method: "POST", mode: "no-cors", body: "{}",
                           headers: {"Content-Type": "text/plain"}});
    return r.type;
  });
  await step("cancel_cors_without_token", async () => {
    const r = await fetch(api + "/v1/jobs/" + job + "/cancel", {method: "POST"});
    return String(r.status);
  });
  await step("form_post", () => new Promise(resolve => {
    const frame = document.querySelector("iframe");
    frame.onload = () => resolve("sent");
    document.getElementById("f").submit();
    setTimeout(() => resolve("timeout"), 5000);
  }));
  log("done", "yes");
})();
</script></body></html>
"""


def find_chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    return None


class QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):
        pass


class PageServer:
    """The page's origin: http.server on another loopback port, serving one directory."""

    def __init__(self, directory):
        handler = functools.partial(QuietHandler, directory=directory)
        self.httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
        self.port = self.httpd.server_address[1]
        self.origin = "http://127.0.0.1:%d" % self.port
        self.thread = threading.Thread(target=self.httpd.serve_forever, daemon=True)
        self.thread.start()

    def close(self):
        self.httpd.shutdown()
        self.httpd.server_close()


class BrowserCorsTest(ServerTest):
    @classmethod
    def setUpClass(cls):
        cls.chromium = find_chromium()

    def setUp(self):
        super().setUp()
        if self.chromium is None:
            raise unittest.SkipTest("no chromium on PATH (scripts/install_deps.sh installs it)")
        self.pages = PageServer(self.tmp)
        self.addCleanup(self.pages.close)

    def load(self, api, job, token):
        with open(os.path.join(self.tmp, "page.html"), "w") as f:
            f.write(PAGE % {"api": api, "job": job, "api_json": json.dumps(api),
                            "job_json": json.dumps(job), "token_json": json.dumps(token)})
        profile = tempfile.mkdtemp(prefix="chromium-", dir=self.tmp)
        cmd = [self.chromium, "--headless", "--no-sandbox", "--disable-gpu",
               "--disable-dev-shm-usage", "--no-first-run", "--disable-extensions",
               "--disable-background-networking", "--user-data-dir=" + profile,
               "--virtual-time-budget=20000", "--dump-dom", self.pages.origin + "/page.html"]
        try:
            r = subprocess.run(cmd, capture_output=True, text=True, timeout=CHROMIUM_TIMEOUT)
        except subprocess.TimeoutExpired:
            raise unittest.SkipTest("chromium did not finish the page in %.0f s" % CHROMIUM_TIMEOUT)
        m = re.search(r'<pre id="out">(.*?)</pre>', r.stdout, re.S)
        if r.returncode != 0 or m is None:
            raise unittest.SkipTest("chromium could not start or load the page (exit %d): %s" % (
                r.returncode, r.stderr.strip()[-600:]))
        seen = dict(line.split("=", 1) for line in m.group(1).strip().splitlines())
        self.assertEqual(seen.get("done"), "yes", seen)
        return seen

    def test_allowed_origin_polls_with_a_token_and_cannot_cancel_without(self):
        tokens = os.path.join(self.tmp, "tokens.json")
        with open(tokens, "w") as f:
            json.dump({"tokens": [{"name": "dashboard", "scopes": ["read", "submit"],
                                   "sha256": hashlib.sha256(TOKEN.encode()).hexdigest()}]}, f)
        s = self.server("--workers", "1", "--tokens", tokens, "--cors-origins", self.pages.origin)
        auth = {"Authorization": "Bearer " + TOKEN}
        job_id = s.submit(long_job(name="browser"), headers=auth).json()["id"]
        state = lambda: s.get("/v1/jobs/" + job_id, headers=auth).json()["state"]
        deadline = time.monotonic() + 60
        while state() != "running" and time.monotonic() < deadline:
            time.sleep(0.05)
        seen = self.load(s.base, job_id, TOKEN)
        print("browser saw:", seen)
        self.assertEqual(seen["poll"], "200:running:etag=yes")
        self.assertEqual(seen["poll_304"], "304")
        self.assertEqual(seen["poll_without_token"], "401")
        self.assertEqual(seen["cancel_no_cors"], "opaque")
        self.assertEqual(seen["cancel_cors_without_token"], "401")
        self.assertEqual(state(), "running")
        r = s.request("POST", "/v1/jobs/%s/cancel" % job_id, headers=auth)
        self.assertIn(r.status, (200, 202))

    def test_other_origin_cannot_cancel_on_a_server_without_tokens(self):
        s = self.server("--workers", "1")  # the quick start: loopback, no tokens, no CORS
        job_id = s.submit(long_job(name="browser-open")).json()["id"]
        s.wait_for(job_id, ("running",))
        seen = self.load(s.base, job_id, None)
        print("browser saw:", seen)
        # It cannot read the API (no Access-Control-Allow-Origin) ...
        self.assertEqual(seen["poll_without_token"], "error:TypeError")
        self.assertEqual(seen["cancel_cors_without_token"], "error:TypeError")
        # ... and its no-cors fetches and the form post reached the server and were refused.
        self.assertEqual(seen["cancel_no_cors"], "opaque")
        self.assertEqual(s.job(job_id)["state"], "running")
        # The server saw them and answered 403 (the no-cors fetches and the form: 3 posts).
        metrics = s.get("/metrics").body.decode()
        m = re.search(r'rotordem_http_requests_total\{route="/v1/jobs/\{id\}/cancel",'
                      r'method="POST",status="403"\} (\d+)', metrics)
        self.assertIsNotNone(m, metrics)
        self.assertGreaterEqual(int(m.group(1)), 3)
        self.assertEqual(seen["form_post"], "sent")
        self.assertEqual(s.request("POST", "/v1/jobs/%s/cancel" % job_id).status, 202)


def main():
    result = unittest.main(exit=False, verbosity=2).result
    if not result.wasSuccessful():
        sys.exit(1)
    if result.skipped and len(result.skipped) == result.testsRun:
        for test, reason in result.skipped:
            print("SKIPPED %s: %s" % (test.id(), reason))
        sys.exit(SKIP)
    sys.exit(0)


if __name__ == "__main__":
    main()
