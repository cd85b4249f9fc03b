#!/usr/bin/env python3
"""Load benchmark of `rotordem serve` with wrk (Debian's `wrk`): status polls with every worker
busy, and a submission storm (accepted vs 503 + Retry-After). Not a test: it measures and prints
a Markdown table (tests/bench/README.md, "HTTP load").

  python3 tests/bench/http_load.py BUILD/server/rotordem [--seconds 15] [--workers 2]

Each scenario starts its own server on a free loopback port with a fresh data directory:
  1. `--workers W`: W long jobs keep every worker busy (and the cores: the numbers include the
     contention a real server sees), then wrk polls GET /v1/jobs/{id} (200 with a body),
     the same with If-None-Match (304 while nothing changed: what a dashboard sends) and
     GET /v1/jobs?limit=50, each with 2 threads and 16 connections for --seconds.
  2. the same poll with API tokens on (--tokens): the cost of hashing the bearer token.
  3. a storm: every worker busy, wrk POSTs a valid job (validation, cost estimate, SQLite insert
     with fsync) as fast as 16 connections can; the queue (--queue-size 64) takes 64 and the rest
     get 503 with Retry-After. A Lua script counts the statuses and checks every 503's header.
"""

import argparse
import hashlib
import http.client
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "server"))
import harness  # noqa: E402  (the server tests' job builders and Server class)

TOKEN = "bench-token-0123456789abcdef0123456789"

STORM_LUA = r"""
local threads = {}
function setup(thread) table.insert(threads, thread) end
function init(args)
  counts = {}
  missing_retry_after = 0
  wrk.method = "POST"
  wrk.headers["Content-Type"] = "application/json"
  local f = io.open(os.getenv("ROTORDEM_STORM_BODY"), "r")
  wrk.body = f:read("*a")
  f:close()
end
function response(status, headers, body)
  counts[status] = (counts[status] or 0) + 1
  if status == 503 and headers["Retry-After"] == nil then
    missing_retry_after = missing_retry_after + 1
  end
end
function done(summary, latency, requests)
  local total = {}
  local missing = 0
  for _, t in ipairs(threads) do
    local c = t:get("counts")
    for k, v in pairs(c) do total[k] = (total[k] or 0) + v end
    missing = missing + t:get("missing_retry_after")
  end
  for k, v in pairs(total) do io.write(string.format("STATUS %d %d\n", k, v)) end
  io.write(string.format("MISSING_RETRY_AFTER %d\n", missing))
end
"""


def wrk(url, seconds, headers=(), script=None, env=None, connections=16, threads=2):
    cmd = ["wrk", "-t%d" % threads, "-c%d" % connections, "-d%ds" % seconds, "--latency",
           "--timeout", "10s"]
    for h in headers:
        cmd += ["-H", h]
    if script:
        cmd += ["-s", script]
    cmd.append(url)
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=seconds + 60,
                       env=dict(os.environ, **(env or {})))
    if r.returncode != 0:
        raise RuntimeError("wrk failed: %s %s" % (r.stdout, r.stderr))
    out = r.stdout

    def latency(p):
        m = re.search(r"^\s+%s%%\s+([\d.]+)(us|ms|s)\s*$" % p, out, re.M)
        value, unit = float(m.group(1)), m.group(2)
        return value * {"us": 1e-3, "ms": 1.0, "s": 1e3}[unit]  # [ms]

    rps = float(re.search(r"Requests/sec:\s+([\d.]+)", out).group(1))
    total = int(re.search(r"(\d+) requests in", out).group(1))
    non2xx = re.search(r"Non-2xx or 3xx responses: (\d+)", out)
    statuses = {int(k): int(v) for k, v in re.findall(r"^STATUS (\d+) (\d+)$", out, re.M)}
    missing = re.search(r"^MISSING_RETRY_AFTER (\d+)$", out, re.M)
    return {"p50": latency(50), "p99": latency(99), "rps": rps, "requests": total,
            "non2xx": int(non2xx.group(1)) if non2xx else 0, "statuses": statuses,
            "missing_retry_after": int(missing.group(1)) if missing else None, "raw": out}


def busy_server(tmp, name, workers, extra=(), auth=None):
    s = harness.Server(os.path.join(tmp, name), "--workers", str(workers), "--queue-size", "64",
                       "--handler-threads", "2", *extra, binary=harness.BINARY)
    s.start()
    headers = {"Authorization": "Bearer " + auth} if auth else {}
    ids = []
    for i in range(workers):
        r = s.submit(harness.long_job(name="busy-%d" % i), headers=headers)
        assert r.status == 202, r
        ids.append(r.json()["id"])
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        states = [s.get("/v1/jobs/" + i, headers=headers).json()["state"] for i in ids]
        if all(st == "running" for st in states):
            return s, ids
        time.sleep(0.05)
    raise RuntimeError("workers did not all start: %s" % states)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("binary")
    ap.add_argument("--seconds", type=int, default=15)
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    harness.BINARY = os.path.abspath(args.binary)
    if shutil.which("wrk") is None:
        sys.exit("http_load: wrk not found (apt-get install wrk; scripts/install_deps.sh)")
    tmp = tempfile.mkdtemp(prefix="rotordem-http-load-")
    rows = []
    servers = []
    try:
        s, ids = busy_server(tmp, "open", args.workers)
        servers.append(s)
        url = s.base + "/v1/jobs/" + ids[0]
        r = s.get("/v1/jobs/" + ids[0])
        etag = r.headers["etag"]
        rows.append(("GET /v1/jobs/{id} (200)", wrk(url, args.seconds)))
        # The ETag changes when the job's progress does; polls in between are 304.
        rows.append(("GET /v1/jobs/{id} If-None-Match", wrk(url, args.seconds,
                                                           ["If-None-Match: " + etag])))
        rows.append(("GET /v1/jobs?limit=50", wrk(s.base + "/v1/jobs?limit=50", args.seconds)))
        s.kill()

        tokens = os.path.join(tmp, "tokens.json")
        with open(tokens, "w") as f:
            json.dump({"tokens": [{"name": "bench", "scopes": ["admin"],
                                   "sha256": hashlib.sha256(TOKEN.encode()).hexdigest()}]}, f)
        s, ids = busy_server(tmp, "auth", args.workers, ("--tokens", tokens), auth=TOKEN)
        servers.append(s)
        rows.append(("GET /v1/jobs/{id} (200), tokens on",
                     wrk(s.base + "/v1/jobs/" + ids[0], args.seconds,
                         ["Authorization: Bearer " + TOKEN])))
        s.kill()

        s, ids = busy_server(tmp, "storm", args.workers)
        servers.append(s)
        body = os.path.join(tmp, "storm.json")
        with open(body, "w") as f:
            json.dump(harness.long_job(name="storm"), f)
        script = os.path.join(tmp, "storm.lua")
        with open(script, "w") as f:
            f.write(STORM_LUA)
        storm = wrk(s.base + "/v1/jobs", args.seconds, script=script,
                    env={"ROTORDEM_STORM_BODY": body})
        rows.append(("POST /v1/jobs storm", storm))
        listed = s.get("/v1/jobs?state=queued&limit=500").json()["jobs"]
        s.kill()
    finally:
        for s in servers:
            s.kill()
        shutil.rmtree(tmp, ignore_errors=True)

    print("| request (%d workers busy, wrk -t2 -c16 -d%ds) | requests/s | p50 [ms] | p99 [ms] |"
          " statuses |" % (args.workers, args.seconds))
    print("|---|---:|---:|---:|---|")
    for name, r in rows:
        statuses = (", ".join("%d: %d" % kv for kv in sorted(r["statuses"].items()))
                    if r["statuses"] else "%d ok, %d other" % (r["requests"] - r["non2xx"], r["non2xx"]))
        print("| %s | %.0f | %.2f | %.2f | %s |" % (name, r["rps"], r["p50"], r["p99"], statuses))
    print()
    print("storm: %d accepted (202), %d refused (503), %s 503 without Retry-After; "
          "%d queued jobs listed afterwards (queue size 64)" % (
              storm["statuses"].get(202, 0), storm["statuses"].get(503, 0),
              storm["missing_retry_after"], len(listed)))
    if storm["missing_retry_after"]:
        sys.exit("a 503 without Retry-After")


if __name__ == "__main__":
    main()
