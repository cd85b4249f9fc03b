"""Bearer tokens, scopes and job ownership (server/http/auth.h); CORS and the browser rules
(server/http/cors.h): every scope, another token's job is 404, preflights, and a cross-origin
state change without a token never changes state. Start-up rules: a non-loopback address needs
tokens (or --insecure-no-auth), a bad tokens file is refused naming the entry. The job store
migration from schema 1 (no owners) and `rotordem token-hash`."""

import hashlib
import json
import os
import sqlite3
import subprocess
import unittest

import harness
from harness import Server, ServerTest, SharedServerTest, adiletta_job, long_job

TOKENS = {  # name: (token, scopes)
    "reader": ("reader-token-0123456789", ["read"]),
    "alice": ("alice-token-0123456789", ["read", "submit"]),
    "bob": ("bob-token-0123456789", ["read", "submit"]),
    "writer": ("writer-token-0123456789", ["submit"]),
    "boss": ("boss-token-0123456789", ["admin"]),
}
ALLOWED = "http://127.0.0.1:1"   # an allowed browser origin (nothing needs to listen there)
EVIL = "http://evil.example"


def write_tokens(directory, tokens=TOKENS):
    path = os.path.join(directory, "tokens.json")
    with open(path, "w") as f:
        json.dump({"tokens": [{"name": name, "scopes": scopes,
                               "sha256": hashlib.sha256(token.encode()).hexdigest()}
                              for name, (token, scopes) in tokens.items()]}, f)
    return path


def bearer(name):
    return {"Authorization": "Bearer " + TOKENS[name][0]}


class TokenServer(Server):
    """A server whose helper calls (job, wait_for) use the admin token."""

    def request(self, method, path, body=None, headers=None, timeout=30.0):
        headers = dict(headers or {})
        if getattr(self, "default_token", None) and "Authorization" not in headers:
            headers["Authorization"] = "Bearer " + self.default_token
        return super().request(method, path, body=body, headers=headers, timeout=timeout)


class AuthTest(SharedServerTest):
    @classmethod
    def setUpClass(cls):
        import tempfile
        cls.shared_dir = tempfile.mkdtemp(prefix="rotordem-server-test-")
        tokens = write_tokens(cls.shared_dir)
        cls.shared = TokenServer(os.path.join(cls.shared_dir, "data"), "--workers", "1",
                                 "--tokens", tokens, "--cors-origins", ALLOWED + ",https://lab.example")
        cls.shared.start()

    def setUp(self):
        super().setUp()
        self.s.default_token = None  # the helpers' token (wait_for); set by a test, reset here

    def as_(self, name, method, path, body=None, headers=None):
        h = dict(bearer(name)) if name else {}
        h.update(headers or {})
        if isinstance(body, (dict, list)):
            h.setdefault("Content-Type", "application/json")
        return self.s.request(method, path, body=body, headers=h)

    def submit_as(self, name, job, headers=None):
        r = self.as_(name, "POST", "/v1/jobs", job, headers)
        self.assertEqual(r.status, 202, r)
        return r.json()["id"]

    def test_public_routes_need_no_token(self):
        for path in ("/livez", "/readyz", "/v1/openapi.json", "/v1/problems/unauthorized"):
            r = self.s.get(path)
            self.assertIn(r.status, (200, 503), (path, r))
            self.assertNotEqual(r.status, 401)
        # A wrong token on a public route is ignored, not a 401.
        self.assertEqual(self.s.get("/livez", headers={"Authorization": "Bearer nope"}).status,
                         200)

    def test_missing_and_invalid_tokens_are_401(self):
        p = self.assertProblem(self.s.get("/v1/jobs"), 401, "unauthorized")
        self.assertIn("Bearer", p["detail"])
        r = self.s.get("/v1/jobs")
        self.assertTrue(r.headers["www-authenticate"].startswith('Bearer realm="rotordem"'), r)
        self.assertNotIn("error=", r.headers["www-authenticate"])
        for value in ("Bearer wrong-token", "Bearer " + TOKENS["alice"][0] + "x",
                      "Basic YWxpY2U6cHc=", "Bearer", "bearer  "):
            r = self.s.get("/v1/jobs", headers={"Authorization": value})
            self.assertProblem(r, 401, "unauthorized")
            self.assertIn('error="invalid_token"', r.headers["www-authenticate"], value)
        # The scheme is case-insensitive (RFC 9110 11.1).
        r = self.s.get("/v1/jobs", headers={"Authorization": "bEaReR " + TOKENS["alice"][0]})
        self.assertEqual(r.status, 200, r)

    def test_each_scope(self):
        job = adiletta_job(name="scopes", speeds=(3000.0,), revolutions=20, discard=5)
        # read: GET yes, POST no.
        self.assertEqual(self.as_("reader", "GET", "/v1/jobs").status, 200)
        r = self.as_("reader", "POST", "/v1/jobs", job)
        p = self.assertProblem(r, 403, "forbidden")
        self.assertEqual(p["scope"], "submit")
        self.assertIn('error="insufficient_scope"', r.headers["www-authenticate"])
        # submit without read: may submit, cannot poll.
        writer_job = self.submit_as("writer", job)
        p = self.assertProblem(self.as_("writer", "GET", "/v1/jobs/" + writer_job), 403,
                               "forbidden")
        self.assertEqual(p["scope"], "read")
        # admin: /metrics and everything else; the others may not read /metrics.
        self.assertEqual(self.as_("boss", "GET", "/metrics").status, 200)
        self.assertProblem(self.as_("alice", "GET", "/metrics"), 403, "forbidden")
        self.assertProblem(self.as_(None, "GET", "/metrics"), 401, "unauthorized")
        self.assertEqual(self.as_("boss", "GET", "/v1/jobs/" + writer_job).json()["owner"],
                         "writer")

    def test_another_tokens_job_is_invisible(self):
        job_id = self.submit_as("alice", long_job(name="alice-long"))
        absent = "0" * 32
        mine = self.as_("alice", "GET", "/v1/jobs/" + job_id)
        self.assertEqual(mine.status, 200)
        self.assertEqual(mine.json()["owner"], "alice")
        for name in ("bob", "reader"):
            for method, path in (("GET", ""), ("GET", "/result"), ("GET", "/result.h5"),
                                 ("GET", "/speeds/0/orbit"), ("POST", "/cancel"),
                                 ("DELETE", "")):
                theirs = self.as_(name, method, "/v1/jobs/" + job_id + path)
                if name == "reader" and method != "GET":
                    self.assertProblem(theirs, 403, "forbidden")  # the scope comes first
                    continue
                nothing = self.as_(name, method, "/v1/jobs/" + absent + path)
                p = self.assertProblem(theirs, 404, "not-found")
                q = self.assertProblem(nothing, 404, "not-found")
                # Exactly the answer for a job that does not exist, but for the id.
                self.assertEqual(p["detail"].replace(job_id, "ID"),
                                 q["detail"].replace(absent, "ID"), (method, path))
            listed = [j["id"] for j in self.as_(name, "GET", "/v1/jobs?limit=500").json()["jobs"]]
            self.assertNotIn(job_id, listed)
        self.assertIn(job_id, [j["id"] for j in
                               self.as_("alice", "GET", "/v1/jobs?limit=500").json()["jobs"]])
        # admin sees, lists and may cancel and delete it.
        self.assertIn(job_id, [j["id"] for j in
                               self.as_("boss", "GET", "/v1/jobs?limit=500").json()["jobs"]])
        self.assertEqual(self.as_("alice", "GET", "/v1/jobs/" + job_id).json()["state"] in
                         ("queued", "running"), True)
        self.assertIn(self.as_("boss", "POST", "/v1/jobs/%s/cancel" % job_id).status, (200, 202))
        self.s.default_token = TOKENS["boss"][0]
        self.s.wait_finished(job_id)
        self.assertProblem(self.as_("bob", "DELETE", "/v1/jobs/" + job_id), 404, "not-found")
        self.assertEqual(self.as_("boss", "DELETE", "/v1/jobs/" + job_id).status, 204)

    def test_owner_cancels_and_deletes_its_own(self):
        job_id = self.submit_as("bob", long_job(name="bob-long"))
        self.assertIn(self.as_("bob", "POST", "/v1/jobs/%s/cancel" % job_id).status, (200, 202))
        self.s.default_token = TOKENS["boss"][0]
        self.s.wait_finished(job_id)
        self.assertEqual(self.as_("bob", "DELETE", "/v1/jobs/" + job_id).status, 204)

    def test_idempotency_keys_do_not_cross_owners(self):
        job = adiletta_job(name="idem", speeds=(3000.0,), revolutions=20, discard=5)
        key = {"Idempotency-Key": "shared-key-1"}
        first = self.submit_as("alice", job, key)
        again = self.as_("alice", "POST", "/v1/jobs", job, key)
        self.assertEqual((again.status, again.json()["id"]), (200, first))
        p = self.assertProblem(self.as_("bob", "POST", "/v1/jobs", job, key), 422,
                               "idempotency-key-reused")
        self.assertNotIn(first, json.dumps(p))
        self.assertNotIn("job", p)

    def test_preflight_from_an_allowed_origin(self):
        path = "/v1/jobs/%s/cancel" % ("0" * 32)
        r = self.s.request("OPTIONS", path, headers={
            "Origin": ALLOWED, "Access-Control-Request-Method": "POST",
            "Access-Control-Request-Headers": "authorization, content-type"})
        self.assertEqual(r.status, 204, r)
        self.assertEqual(r.headers["access-control-allow-origin"], ALLOWED)
        self.assertIn("POST", r.headers["access-control-allow-methods"])
        allow_headers = r.headers["access-control-allow-headers"].lower()
        for h in ("authorization", "content-type", "if-none-match", "idempotency-key"):
            self.assertIn(h, allow_headers)
        self.assertGreater(int(r.headers["access-control-max-age"]), 0)
        self.assertIn("Origin", r.headers["vary"])
        self.assertNotIn("access-control-allow-credentials", r.headers)

    def test_preflight_from_another_origin_is_refused(self):
        r = self.s.request("OPTIONS", "/v1/jobs", headers={
            "Origin": EVIL, "Access-Control-Request-Method": "POST"})
        p = self.assertProblem(r, 403, "origin-not-allowed")
        self.assertEqual(p["origin"], EVIL)
        self.assertNotIn("access-control-allow-origin", r.headers)
        # An OPTIONS that is no preflight lists the methods.
        r = self.s.request("OPTIONS", "/v1/jobs")
        self.assertEqual(r.status, 204)
        self.assertEqual(r.headers["allow"], "GET, HEAD, POST, OPTIONS")

    def test_cors_headers_only_for_allowed_origins(self):
        r = self.as_("alice", "GET", "/v1/jobs", headers={"Origin": ALLOWED})
        self.assertEqual(r.headers["access-control-allow-origin"], ALLOWED)
        exposed = r.headers["access-control-expose-headers"].lower()
        for h in ("etag", "retry-after", "content-disposition", "location"):
            self.assertIn(h, exposed)
        self.assertIn("Origin", r.headers["vary"])
        # Problems carry them too, so that a page can read why it was refused.
        r = self.s.get("/v1/jobs", headers={"Origin": ALLOWED})
        self.assertEqual((r.status, r.headers["access-control-allow-origin"]), (401, ALLOWED))
        for origin in (EVIL, "null", ALLOWED + "/", "http://127.0.0.1:10"):
            r = self.as_("alice", "GET", "/v1/jobs", headers={"Origin": origin})
            self.assertEqual(r.status, 200)
            self.assertNotIn("access-control-allow-origin", r.headers, origin)
            self.assertIn("Origin", r.headers["vary"])

    def test_early_answers_carry_cors_headers(self):
        # A 413 is answered before the body is read (session.cc, reject()): the page of an
        # allowed origin must still be able to read it. (A 431 cannot: the header that would
        # name the origin is the part that was not read.)
        body = b"[" + b"0," * (5 << 20) + b"0]"
        r = self.as_("alice", "POST", "/v1/jobs", body,
                     headers={"Origin": ALLOWED, "Content-Type": "application/json"})
        self.assertProblem(r, 413, "body-too-large")
        self.assertEqual(r.headers["access-control-allow-origin"], ALLOWED)
        self.assertIn("Origin", r.headers["vary"])
        r = self.as_("alice", "POST", "/v1/jobs", body,
                     headers={"Origin": EVIL, "Content-Type": "application/json"})
        self.assertEqual(r.status, 413)
        self.assertNotIn("access-control-allow-origin", r.headers)

    def test_cross_origin_state_change_is_refused_even_with_a_token(self):
        job_id = self.submit_as("alice", long_job(name="cross-origin"))
        for headers in ({"Origin": EVIL}, dict(bearer("alice"), Origin=EVIL),
                        dict(bearer("alice"), Origin="null")):
            r = self.s.request("POST", "/v1/jobs/%s/cancel" % job_id, headers=headers)
            self.assertProblem(r, 403, "origin-not-allowed")
        # An allowed origin without a token: 401.
        r = self.s.request("POST", "/v1/jobs/%s/cancel" % job_id, headers={"Origin": ALLOWED})
        self.assertProblem(r, 401, "unauthorized")
        self.assertIn(self.as_("alice", "GET", "/v1/jobs/" + job_id).json()["state"],
                      ("queued", "running"))
        r = self.as_("alice", "POST", "/v1/jobs/%s/cancel" % job_id, headers={"Origin": ALLOWED})
        self.assertIn(r.status, (200, 202), r)
        self.assertEqual(r.headers["access-control-allow-origin"], ALLOWED)
        self.s.default_token = TOKENS["boss"][0]
        self.s.wait_finished(job_id)


class OpenServerBrowserRulesTest(ServerTest):
    """The loopback default (no tokens): the browser rules alone keep other sites out."""

    def test_cross_origin_requests_cannot_change_state(self):
        s = self.server("--workers", "1", "--cors-origins", ALLOWED)
        job_id = s.submit(long_job(name="victim")).json()["id"]
        s.wait_for(job_id, ("running",))
        cancel = "/v1/jobs/%s/cancel" % job_id
        # What a page on another site can send without a preflight: no-cors fetch and forms.
        attempts = [
            ("POST", cancel, None, {"Origin": EVIL}),
            ("POST", cancel, b"x=1", {"Origin": EVIL,
                                      "Content-Type": "application/x-www-form-urlencoded"}),
            ("POST", cancel, b"{}", {"Origin": EVIL, "Content-Type": "text/plain"}),
            ("POST", cancel, None, {"Origin": "null"}),
            ("DELETE", "/v1/jobs/" + job_id, None, {"Origin": EVIL}),
            ("POST", "/v1/jobs", json.dumps(long_job()), {"Origin": EVIL,
                                                          "Content-Type": "text/plain"}),
        ]
        before = len(s.get("/v1/jobs?limit=500").json()["jobs"])
        for method, path, body, headers in attempts:
            r = s.request(method, path, body=body, headers=headers)
            self.assertProblem(r, 403, "origin-not-allowed")
        # Without an Origin (not a browser), a body must still be JSON.
        r = s.request("POST", "/v1/jobs", body=json.dumps(long_job()),
                      headers={"Content-Type": "text/plain"})
        self.assertProblem(r, 415, "unsupported-media-type")
        r = s.request("POST", "/v1/jobs", body=json.dumps(long_job()))
        self.assertProblem(r, 415, "unsupported-media-type")
        self.assertEqual(s.job(job_id)["state"], "running")
        self.assertEqual(len(s.get("/v1/jobs?limit=500").json()["jobs"]), before)
        # A DNS-rebinding page: Host is its own name, so Origin matches Host. Refused.
        rebound = "attacker.example:%d" % s.port
        r = s.request("POST", cancel, headers={"Host": rebound, "Origin": "http://" + rebound})
        self.assertProblem(r, 403, "host-not-allowed")
        r = s.request("GET", "/v1/jobs", headers={"Host": rebound})
        self.assertProblem(r, 403, "host-not-allowed")
        self.assertEqual(s.job(job_id)["state"], "running")
        # The server's own origin (its dashboard) and an allowed origin may.
        own = "http://127.0.0.1:%d" % s.port
        r = s.request("GET", "/v1/jobs", headers={"Host": "localhost:%d" % s.port})
        self.assertEqual(r.status, 200)
        r = s.request("POST", cancel, headers={"Origin": own})
        self.assertIn(r.status, (200, 202), r)
        s.wait_finished(job_id)
        second = s.submit(long_job(name="second")).json()["id"]
        r = s.request("POST", "/v1/jobs/%s/cancel" % second, headers={"Origin": ALLOWED})
        self.assertIn(r.status, (200, 202), r)
        self.assertEqual(r.headers["access-control-allow-origin"], ALLOWED)
        s.wait_finished(second)
        self.assertIsNone(s.job(second)["owner"])


class StartupRulesTest(ServerTest):
    def run_serve(self, *args):
        return subprocess.run([harness.BINARY, "serve", "--data", self.data_dir()] + list(args),
                              capture_output=True, text=True, timeout=30)

    def test_non_loopback_needs_tokens(self):
        r = self.run_serve("--listen", "0.0.0.0:0")
        self.assertEqual(r.returncode, 2, r)
        self.assertIn("not a loopback address", r.stderr)
        self.assertIn("--tokens", r.stderr)
        self.assertIn("--insecure-no-auth", r.stderr)
        self.assertFalse(os.path.exists(self.data_dir()), "refused before touching the data")
        # Explicitly insecure, or with tokens, the options are accepted: the server goes on to
        # bind (192.0.2.1, TEST-NET-1, is not on this machine, so nothing is exposed).
        for extra in (["--insecure-no-auth"], ["--tokens", write_tokens(self.tmp)]):
            r = self.run_serve("--listen", "192.0.2.1:0", *extra)
            self.assertEqual(r.returncode, 1, r)
            self.assertIn("cannot listen on 192.0.2.1", r.stderr)
        r = self.run_serve("--listen", "127.0.0.1:0", "--insecure-no-auth",
                           "--tokens", write_tokens(self.tmp))
        self.assertEqual(r.returncode, 2, r)
        self.assertIn("contradict", r.stderr)

    def test_bad_tokens_files_name_the_entry(self):
        cases = [
            ({"tokens": [{"name": "a", "scopes": ["read"], "sha256": "secret-token"}]},
             "/tokens/0/sha256"),
            ({"tokens": [{"name": "a", "scopes": ["write"],
                          "sha256": hashlib.sha256(b"x").hexdigest()}]}, "/tokens/0/scopes/0"),
            ({"tokens": [{"name": "a", "scopes": ["read"], "sha256": hashlib.sha256(b"x").hexdigest()},
                         {"name": "a", "scopes": ["read"], "sha256": hashlib.sha256(b"y").hexdigest()}]},
             "/tokens/1/name"),
            ({"tokens": []}, "/tokens"),
            ({"tokens": [{"name": "a b", "scopes": ["read"],
                          "sha256": hashlib.sha256(b"x").hexdigest()}]}, "/tokens/0/name"),
        ]
        path = os.path.join(self.tmp, "bad.json")
        for doc, pointer in cases:
            with open(path, "w") as f:
                json.dump(doc, f)
            r = self.run_serve("--listen", "127.0.0.1:0", "--tokens", path)
            self.assertEqual(r.returncode, 2, r)
            self.assertIn(pointer, r.stderr)
        r = self.run_serve("--listen", "127.0.0.1:0", "--tokens", os.path.join(self.tmp, "none"))
        self.assertEqual(r.returncode, 2, r)
        self.assertIn("cannot read", r.stderr)
        r = self.run_serve("--cors-origins", "http://x.example/")
        self.assertEqual(r.returncode, 2, r)
        self.assertIn("--cors-origins", r.stderr)

    def test_config_file_keys(self):
        config = os.path.join(self.tmp, "config.json")
        with open(config, "w") as f:
            json.dump({"tokens": write_tokens(self.tmp), "cors_origins": [ALLOWED]}, f)
        s = self.server("--config", config)
        self.assertProblem(s.get("/v1/jobs"), 401, "unauthorized")
        r = s.get("/livez", headers={"Origin": ALLOWED})
        self.assertEqual(r.headers["access-control-allow-origin"], ALLOWED)
        with open(config, "w") as f:
            json.dump({"insecure_no_auth": "yes"}, f)
        r = subprocess.run([harness.BINARY, "serve", "--config", config], capture_output=True,
                           text=True, timeout=30)
        self.assertEqual(r.returncode, 2)
        self.assertIn("/insecure_no_auth: must be a boolean", r.stderr)


class MigrationTest(ServerTest):
    V1_SCHEMA = """CREATE TABLE jobs (
      seq INTEGER PRIMARY KEY AUTOINCREMENT, id TEXT NOT NULL UNIQUE, name TEXT NOT NULL,
      state TEXT NOT NULL, document TEXT NOT NULL, idempotency_key TEXT UNIQUE,
      submitted_ms INTEGER NOT NULL, started_ms INTEGER NOT NULL DEFAULT 0,
      finished_ms INTEGER NOT NULL DEFAULT 0, updated_ms INTEGER NOT NULL, cost TEXT NOT NULL,
      warnings TEXT NOT NULL, speeds_done INTEGER NOT NULL DEFAULT 0,
      speeds_total INTEGER NOT NULL DEFAULT 0, current_speed_rpm REAL, last_speed_rpm REAL,
      eta_s REAL, attempts INTEGER NOT NULL DEFAULT 0, error_reason TEXT NOT NULL DEFAULT '',
      error_details TEXT NOT NULL DEFAULT '[]', steps INTEGER NOT NULL DEFAULT 0,
      result_bytes INTEGER NOT NULL DEFAULT 0);
    CREATE INDEX jobs_by_state ON jobs(state, seq);"""

    def test_schema_1_store_gets_owners(self):
        os.makedirs(self.data_dir())
        db_path = os.path.join(self.data_dir(), "rotordem.sqlite3")
        db = sqlite3.connect(db_path)
        db.executescript(self.V1_SCHEMA)
        old_id = "c" * 32
        db.execute("INSERT INTO jobs (id, name, state, document, submitted_ms, updated_ms, cost, "
                   "warnings, error_reason) VALUES (?, 'old', 'failed', '{}', 1, 1, '{}', '[]', "
                   "'from version 1')", (old_id,))
        db.execute("PRAGMA user_version=1")
        db.commit()
        db.close()
        s = Server(self.data_dir(), "--tokens", write_tokens(self.tmp))
        self.servers.append(s)
        s.start()
        old = s.get("/v1/jobs/" + old_id, headers=bearer("boss"))
        self.assertEqual(old.status, 200, old)
        self.assertIsNone(old.json()["owner"])
        self.assertEqual((old.json()["name"], old.json()["state"]), ("old", "failed"))
        self.assertProblem(s.get("/v1/jobs/" + old_id, headers=bearer("alice")), 404, "not-found")
        new_id = s.submit(adiletta_job(speeds=(3000.0,), revolutions=20, discard=5),
                          headers=bearer("alice")).json()["id"]
        s.kill()
        db = sqlite3.connect(db_path)
        self.assertEqual(db.execute("PRAGMA user_version").fetchone()[0], 2)
        self.assertEqual(db.execute("PRAGMA integrity_check").fetchone()[0], "ok")
        owners = dict(db.execute("SELECT id, owner FROM jobs").fetchall())
        self.assertEqual(owners, {old_id: "", new_id: "alice"})
        db.close()


class TokenHashTest(unittest.TestCase):
    def test_hash_and_generate(self):
        r = subprocess.run([harness.BINARY, "token-hash"], input="my token\n",
                           capture_output=True, text=True, timeout=10)
        self.assertEqual(r.returncode, 0, r)
        self.assertEqual(r.stdout.strip(), hashlib.sha256(b"my token").hexdigest())
        # FIPS 180-4 vectors through the same path: "", "abc", and a 2-block tail (56 bytes).
        for text in ("abc", "abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq", "a" * 200):
            r = subprocess.run([harness.BINARY, "token-hash"], input=text + "\n",
                               capture_output=True, text=True, timeout=10)
            self.assertEqual(r.stdout.strip(), hashlib.sha256(text.encode()).hexdigest())
        r = subprocess.run([harness.BINARY, "token-hash", "--generate"], capture_output=True,
                           text=True, timeout=10)
        token, digest = r.stdout.split()
        self.assertRegex(token, "^[0-9a-f]{64}$")
        self.assertEqual(digest, hashlib.sha256(token.encode()).hexdigest())
        r = subprocess.run([harness.BINARY, "token-hash"], input="", capture_output=True,
                           text=True, timeout=10)
        self.assertEqual(r.returncode, 2)


if __name__ == "__main__":
    unittest.main(verbosity=2)
