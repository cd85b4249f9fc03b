#!/usr/bin/env python3
"""Does `automatic`'s tolerance bound the attractor's error? (issue 14)

A tolerance ladder of `rotordem simulate SCENE --revolutions 32 --discard 400` (integrator
automatic by default), every rung scored against ONE tight reference of the same binary
(dopri5 at tolerance 1e-11; --reference rk4 for RK4 at 16384 steps/rev): the Poincare error is
the max over all kept sections of |x|/C, |y|/C, |vx|/(C omega), |vy|/(C omega) of the observed
element, C its bearing's clearance (the error measure of tests/bench/scipy_reference.py). Each
rung prints the error, the run's own estimate (resolution_error), the steps per revolution, its
wall time (the run's wall_time_s: median of --repeats, interleaved) and its warnings.

  /usr/bin/python3 tests/bench/automatic_tolerance.py --rotordem build/relwithdebinfo/server/rotordem \\
      [--scene api/examples/adiletta_rig.json] [--rpm 3000] [--tols 1e-4,...,1e-9] [--repeats 3]
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
SCENE = os.path.join(HERE, "..", "..", "api", "examples", "adiletta_rig.json")


def run(binary, scene, rpm, revs, discard, element, extra, tmp):
    out = os.path.join(tmp, "run.json")
    cmd = [binary, "simulate", scene, "--revolutions", str(revs), "--discard", str(discard),
           "--orbit", "none", "--no-contacts", "--no-bearings", "--poincare", element,
           "--out", out] + (["--rpm", str(rpm)] if rpm else []) + extra
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"{' '.join(cmd)} failed: {p.stderr.strip()}")
    summary = json.loads(p.stdout.strip().splitlines()[-1])
    d = json.load(open(out))
    series = d["series"]["poincare"][element]
    return summary, {k: v["values"] for k, v in series.items()}


def error(a, ref, c, w, period, keys=("x", "y", "vx", "vy")):
    """Max over the sections of the max-norm difference, best phase of a period-n set."""
    n = min(len(a["x"]), len(ref["x"])) - period + 1
    best = float("inf")
    for shift in range(period):
        worst = 0.0
        for k in range(n):
            for key in keys:
                scale = c if key in ("x", "y") else c * w
                worst = max(worst, abs(a[key][k + shift] - ref[key][k]) / scale)
        best = min(best, worst)
    return best


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--rotordem", required=True)
    ap.add_argument("--scene", default=SCENE)
    ap.add_argument("--rpm", type=float, default=0.0)
    ap.add_argument("--element", default="rotor")
    ap.add_argument("--revolutions", type=int, default=32)
    ap.add_argument("--discard", type=int, default=400)
    ap.add_argument("--tols", default="1e-4,1e-5,1e-6,1e-7,1e-8,1e-9")
    ap.add_argument("--integrator", default="automatic")
    ap.add_argument("--reference", choices=["dopri5", "rk4"], default="dopri5")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--period", type=int, default=1, help="period of the orbit (phase search)")
    a = ap.parse_args()
    scene = json.load(open(a.scene))
    c = scene["bearings"][0]["clearance"]
    rpm = a.rpm if a.rpm else scene["drive"]["speed_rpm"]
    w = rpm * 3.141592653589793 / 30.0
    with tempfile.TemporaryDirectory() as tmp:
        ref_args = (["--integrator", "dopri5", "--tolerance", "1e-11"] if a.reference == "dopri5"
                    else ["--integrator", "rk4", "--steps-per-rev", "16384"])
        _, ref = run(a.rotordem, a.scene, rpm, a.revolutions, a.discard, a.element, ref_args, tmp)
        tols = [float(t) for t in a.tols.split(",")]
        walls = {t: [] for t in tols}
        last = {}
        for _ in range(a.repeats):
            for t in tols:
                s, pts = run(a.rotordem, a.scene, rpm, a.revolutions, a.discard, a.element,
                             ["--integrator", a.integrator, "--tolerance", repr(t)], tmp)
                walls[t].append(s["wall_time_s"])
                last[t] = (s, pts)
        print(f"scene {os.path.basename(a.scene)} {rpm:g} rpm, {a.integrator}, reference "
              f"{' '.join(ref_args)}, {a.revolutions} sections after {a.discard} revolutions")
        print("| tolerance | integrator | steps/rev | Poincare error [C] | within | positions only | "
              "resolution_error | wall [s] | warnings |")
        print("|---|---|---|---|---|---|---|---|---|")
        for t in tols:
            s, pts = last[t]
            e = error(pts, ref, c, w, a.period)
            ep = error(pts, ref, c, w, a.period, ("x", "y"))
            warn = "; ".join(x for x in s.get("warnings", []) if "tolerance" in x) or "-"
            print(f"| {t:g} | {s['integrator']} | {s['steps_per_revolution']} | {e:.2g} | "
                  f"{'yes' if e <= t else 'NO'} | {ep:.2g} | {s.get('resolution_error', float('nan')):.2g} | "
                  f"{statistics.median(walls[t]):.3f} | {warn} |", flush=True)


if __name__ == "__main__":
    main()
