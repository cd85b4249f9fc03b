#!/usr/bin/env python3
"""Scaling of `rotordem serve --broker` with the number of `rotordem worker`s (issue 12).

Not a test: measures and prints a Markdown table (and writes CSV with --out).

1. Wall time of a fixed sweep (submit -> succeeded, as a client sees it) on a single node
   (`serve --workers 1`: one core, the embedded default) and through the broker with
   1, 2, 3, 4 workers (each worker one thread), median of --repeats runs.
2. Per-shard overhead: a sweep of N tiny speeds run as N one-speed shards by one worker,
   against the same sweep on a single node: (T_broker - T_single) / N is the cost of a shard's
   round trip (XREADGROUP, GET of the document, load_job, POST of the result, XACK/XDEL, the
   API node's durable write and merge). The workers also log each upload's size and time.

usage: /usr/bin/python3 tests/bench/broker_scaling.py [--bin build/release/server/rotordem]
       [--repeats 3] [--workers 1,2,3,4] [--out tests/bench/results]
"""

import argparse
import csv
import json
import os
import re
import shutil
import statistics
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(os.path.dirname(HERE), "server"))

import harness  # noqa: E402
import broker_harness as bh  # noqa: E402


def fixed_sweep(speeds=16, revolutions=600):
    """Fixed-step speeds of equal, known cost (leapfrog, 1000 steps/rev, fixed transient)."""
    return harness.slow_job(name="scaling", speeds=speeds, revolutions=revolutions)


def tiny_sweep(speeds=40):
    return harness.slow_job(name="tiny", speeds=speeds, revolutions=5)


def run_single(tmp, job):
    s = harness.Server(os.path.join(tmp, "single-%d" % time.monotonic_ns()), "--workers", "1")
    s.start()
    try:
        t0 = time.monotonic()
        job_id = s.submit(job).json()["id"]
        done = s.wait_finished(job_id, timeout=3600)
        assert done["state"] == "succeeded", done
        return time.monotonic() - t0
    finally:
        s.kill()


def run_broker(tmp, job, workers, shard_speeds):
    redis = bh.Redis(tmp).start()
    api = harness.Server(os.path.join(tmp, "api-%d" % time.monotonic_ns()), "--broker", redis.url,
                         "--shard-speeds", str(shard_speeds), "--workers", "1")
    procs = []
    try:
        api.start()
        for i in range(workers):
            procs.append(bh.Worker(tmp, "b%d-%d" % (workers, i), redis.url, api.base,
                                   "--heartbeat", "0.5").start())

        def live():
            m = re.search(r"^rotordem_workers (\S+)$", api.get("/metrics").body.decode(), re.M)
            return m and float(m.group(1)) == workers
        bh.wait_until(live, 60, "worker heartbeats")
        t0 = time.monotonic()
        job_id = api.submit(job).json()["id"]
        done = api.wait_finished(job_id, timeout=3600)
        assert done["state"] == "succeeded", done
        elapsed = time.monotonic() - t0
        uploads = []
        for w in procs:
            uploads += [(int(b), float(ms)) for b, ms in
                        re.findall(r"posted (\d+) bytes in ([\d.]+) ms", w.log_text())]
        return elapsed, uploads
    finally:
        for w in procs:
            w.kill()
        api.kill()
        redis.kill()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", default=os.environ.get("ROTORDEM_BIN", harness.BINARY))
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--workers", default="1,2,3,4")
    ap.add_argument("--out")
    args = ap.parse_args()
    harness.BINARY = args.bin
    tmp = tempfile.mkdtemp(prefix="rotordem-broker-bench-")
    rows = []
    try:
        job = fixed_sweep()
        single = statistics.median(run_single(tmp, job) for _ in range(args.repeats))
        rows.append(("single node (serve --workers 1)", 0, single, 1.0))
        for n in [int(x) for x in args.workers.split(",")]:
            t = statistics.median(run_broker(tmp, job, n, 2)[0] for _ in range(args.repeats))
            rows.append(("broker, %d worker%s" % (n, "" if n == 1 else "s"), n, t, single / t))
        tiny = tiny_sweep()
        n_tiny = len(tiny["sweep"]["speeds_rpm"])
        t_single = statistics.median(run_single(tmp, tiny) for _ in range(args.repeats))
        runs = [run_broker(tmp, tiny, 1, 1) for _ in range(args.repeats)]
        t_broker = statistics.median(r[0] for r in runs)
        uploads = [u for r in runs for u in r[1]]
        overhead_ms = 1000.0 * (t_broker - t_single) / n_tiny
        up_bytes = statistics.median(b for b, _ in uploads) if uploads else float("nan")
        up_ms = statistics.median(ms for _, ms in uploads) if uploads else float("nan")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)

    print("Fixed sweep: %d speeds x %d revolutions (leapfrog, 1000 steps/rev), shards of 2 "
          "speeds; median of %d; load average at the end %s\n" % (
              len(job["sweep"]["speeds_rpm"]), job["run"]["revolutions"], args.repeats,
              os.getloadavg()[0]))
    print("| run | workers | wall [s] | speed-up vs single node |")
    print("|---|---|---|---|")
    for name, n, t, s in rows:
        print("| %s | %d | %.2f | %.2fx |" % (name, n, t, s))
    print("\nPer-shard overhead (%d one-speed shards, 1 worker): single node %.2f s, broker %.2f s"
          " -> %.1f ms per shard; result upload median %d bytes in %.2f ms" % (
              n_tiny, t_single, t_broker, overhead_ms, up_bytes, up_ms))
    if args.out:
        os.makedirs(args.out, exist_ok=True)
        with open(os.path.join(args.out, "broker_scaling.csv"), "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["run", "workers", "wall_s", "speedup"])
            for name, n, t, s in rows:
                w.writerow([name, n, "%.3f" % t, "%.3f" % s])
            w.writerow(["overhead_ms_per_shard", "", "%.2f" % overhead_ms, ""])
            w.writerow(["upload_bytes_median", "", "%d" % up_bytes, ""])
            w.writerow(["upload_ms_median", "", "%.2f" % up_ms, ""])


if __name__ == "__main__":
    main()
