#!/usr/bin/env python3
"""A straightforward Python/scipy implementation of the same model as the bench scene oil_p1:
the rigid Adiletta rotor (M = 16.69 kg, "Jeffcott in short bearings") in two Capone pi-film
short bearings, static unbalance, gravity, 3000 rpm, from the bearing centre at rest; 400
revolutions discarded, 32 Poincare points kept (drive phase 0, t = 400 T .. 431 T).

Timed side by side with rotordem in the same run (the project's rule: both sides of a ratio are
measured live, never a fresh time divided by a stored one). The rotordem side is
`rotordem simulate api/examples/adiletta_rig.json` (the scene oil_p1 of work_precision: its
bending links are rigid), one fresh process per run, its own wall_time_s (the run, without the
process start and the output file; the process wall time is printed too). Every configuration,
scipy or rotordem, runs once per repeat, and the repeats cycle over all configurations
(interleaved), so the machine's load hits both codes alike; the times are medians of --repeats.

Ladders: scipy solve_ivp RK45 and DOP853 over a tolerance ladder; rotordem automatic and dopri5
over --tolerance 1e-3 .. 1e-8, and rk4 at fixed 32 .. 512 steps per revolution.
Error: max over the 32 sections of |x|/C, |y|/C, |vx|/(C omega), |vy|/(C omega) of the rotor,
every run against ONE reference, scipy DOP853 at rtol 1e-13. Printed first: the floor, rotordem
dopri5 at 1e-11 against that reference (the two codes' agreement).
The equal-error ratio interpolates each code's Pareto front (best time at <= error, log-log),
rotordem's over all its methods and over automatic alone.

scipy: see scripts/fetch_scipy.sh (Debian's python3-scipy unpacked, not installed):
  PYTHONPATH=/opt/scipy-root/usr/lib/python3/dist-packages \\
  LD_LIBRARY_PATH=/opt/scipy-root/usr/lib/x86_64-linux-gnu \\
    /usr/bin/python3 tests/bench/scipy_reference.py --rotordem build/relwithdebinfo/server/rotordem --repeats 3
Writes results/scipy.csv (both codes, one row per configuration).
"""
import argparse
import csv
import math
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np
from scipy.integrate import solve_ivp

# Rig (docs/physics.md §1.6, reading A; api/examples/adiletta_rig.json with rigid links).
M = 16.69           # [kg] rotor + journals, one rigid body
R = 0.040           # [m] journal radius
L = 0.016           # [m] bearing length
C = 0.25e-3         # [m] radial clearance
MU = 1.76e-2        # [Pa s]
ME = 11.54e-3 * 61.5e-3  # [kg m] unbalance
G = 9.81
FORCE_FACTOR = MU * R * L**3 / (4 * C * C)  # F = omega * FORCE_FACTOR * f
RPM = 3000.0
DISCARD, KEEP = 400, 32
HERE = os.path.dirname(os.path.abspath(__file__))
SCENE = os.path.join(HERE, "..", "..", "api", "examples", "adiletta_rig.json")


def check_scene(path):
    """The scene file must be the model written out above (rigid links, same constants)."""
    s = json.load(open(path))
    assert all(l.get("rigid", False) for l in s["bending_links"]), "links must be rigid"
    mass = sum(e["mass"] for e in s["elements"] if e["support"]["kind"] == "free")
    b = s["bearings"]
    u = s["unbalances"]
    got = dict(M=mass, R=0.5 * b[0]["diameter"], L=b[0]["length"], C=b[0]["clearance"],
               MU=b[0]["viscosity"], ME=u[0]["mass"] * u[0]["eccentricity"], G=-s["gravity"][1])
    want = dict(M=M, R=R, L=L, C=C, MU=MU, ME=ME, G=G)
    for k in want:
        assert math.isclose(got[k], want[k], rel_tol=1e-12), f"{path}: {k} {got[k]} != {want[k]}"
    assert len(b) == 2 and all(x[k] == b[0][k] for x in b for k in
                               ("diameter", "length", "clearance", "viscosity", "model"))
    assert b[0]["model"] == "capone" and len(u) == 1 and u[0].get("phase", 0.0) == 0.0


def capone(x, y, ux, uy):
    """Capone's force times omega in dimensional rates (core/forces/oil_film.h)."""
    aw = math.hypot(ux, uy)
    if aw == 0.0:
        return 0.0, 0.0
    ca, sa = -ux / aw, -uy / aw
    q = 1.0 - x * x - y * y
    sq = math.sqrt(q)
    cross = y * ca - x * sa
    g = 2.0 / sq * (0.5 * math.pi + math.atan(cross / sq))
    v = (2.0 + cross * g) / q
    along = x * ca + y * sa
    s = along / (1.0 - along * along)
    scale = -aw / q
    return scale * (3.0 * x * v - g * sa - 2.0 * s * ca), scale * (3.0 * y * v + g * ca - 2.0 * s * sa)


def make_rhs(omega):
    def rhs(t, z):
        X, Y, VX, VY = z
        x, y = X / C, Y / C
        eps = math.hypot(x, y)
        if eps > 0.99:  # the DEM's max_film_eccentricity clamp (never reached here)
            x, y = x * 0.99 / eps, y * 0.99 / eps
        fx, fy = capone(x, y, omega * x - 2.0 * VY / C, omega * y + 2.0 * VX / C)
        c, s = math.cos(omega * t), math.sin(omega * t)
        ax = (2.0 * FORCE_FACTOR * fx + ME * omega * omega * c) / M
        ay = (2.0 * FORCE_FACTOR * fy + ME * omega * omega * s) / M - G
        return [VX, VY, ax, ay]
    return rhs


def run(method, tol, rpm=RPM):
    omega = rpm * math.pi / 30.0
    period = 2 * math.pi / omega
    t_sections = period * np.arange(DISCARD, DISCARD + KEEP)
    atol = np.array([tol * C, tol * C, tol * C * omega, tol * C * omega])
    t0 = time.perf_counter()
    sol = solve_ivp(make_rhs(omega), (0.0, t_sections[-1]), [0.0, 0.0, 0.0, 0.0], method=method,
                    rtol=max(tol, 1e-13), atol=atol, t_eval=t_sections)
    wall = time.perf_counter() - t0
    pts = np.stack([sol.y[0] / C, sol.y[1] / C, sol.y[2] / (C * omega), sol.y[3] / (C * omega)], axis=1)
    return wall, sol.nfev / (DISCARD + KEEP), pts


def run_rotordem(binary, integrator, tol=None, steps_per_rev=None, rpm=RPM):
    """One fresh `rotordem simulate` process; returns (run wall, process wall, evals/rev, points)."""
    omega = rpm * math.pi / 30.0
    with tempfile.TemporaryDirectory() as d:
        out = os.path.join(d, "r.json")
        cmd = [binary, "simulate", SCENE, "--rpm", str(rpm), "--integrator", integrator,
               "--discard", str(DISCARD), "--revolutions", str(KEEP), "--orbit", "none",
               "--poincare", "rotor", "--no-contacts", "--no-bearings", "--out", out]
        if tol is not None:
            cmd += ["--tolerance", str(tol)]
        if steps_per_rev is not None:
            cmd += ["--steps-per-rev", str(steps_per_rev)]
        t0 = time.perf_counter()
        proc = subprocess.run(cmd, capture_output=True, text=True)
        wall_process = time.perf_counter() - t0
        line = json.loads(proc.stdout.strip().splitlines()[-1]) if proc.stdout.strip() else {}
        if proc.returncode != 0 or line.get("status") != "completed":
            raise RuntimeError(f"{' '.join(cmd)}: {line.get('status')} {proc.stderr[-500:]}")
        doc = json.load(open(out))
        p = doc["series"]["poincare"]["rotor"]
        pts = np.stack([np.array(p["x"]["values"]) / C, np.array(p["y"]["values"]) / C,
                        np.array(p["vx"]["values"]) / (C * omega),
                        np.array(p["vy"]["values"]) / (C * omega)], axis=1)[-KEEP:]
        evals = doc["summary"]["force_evaluations"]
        return line["wall_time_s"], wall_process, evals / (DISCARD + KEEP), pts, line


def pareto(rows):
    """(error, time) pairs sorted by error with times made monotone (best time at <= error)."""
    rows = sorted((e, t) for e, t in rows if e > 0 and t > 0 and math.isfinite(e))
    out, best = [], float("inf")
    for e, t in rows:
        best = min(best, t)
        out.append((e, best))
    return out


def time_at(front, err):
    """Log-log interpolation of the time needed for error err on a front (None outside it)."""
    for (e0, t0), (e1, t1) in zip(front, front[1:]):
        if e0 <= err <= e1:
            w = (math.log(err) - math.log(e0)) / (math.log(e1) - math.log(e0)) if e1 > e0 else 0
            return math.exp(math.log(t0) + w * (math.log(t1) - math.log(t0)))
    return None


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=os.path.join(HERE, "results"))
    ap.add_argument("--rotordem", default="", help="rotordem binary (without it: scipy only)")
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    check_scene(SCENE)
    t_ref = time.perf_counter()
    _, _, ref = run("DOP853", 1e-13)
    print(f"  reference scipy DOP853 rtol 1e-13: {time.perf_counter() - t_ref:.1f} s", flush=True)
    err = lambda pts: float(np.max(np.abs(pts - ref)))
    jobs = [("scipy", m, t, None) for m, tols in (("RK45", (1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8)),
                                                  ("DOP853", (1e-4, 1e-6, 1e-8, 1e-10)))
            for t in tols]
    if args.rotordem:
        _, _, _, floor_pts, _ = run_rotordem(args.rotordem, "dopri5", tol=1e-11)
        print(f"  floor: rotordem dopri5 1e-11 vs the scipy reference: {err(floor_pts):.3g} C",
              flush=True)
        jobs += [("rotordem", i, t, None) for i in ("automatic", "dopri5")
                 for t in (1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8)]
        jobs += [("rotordem", "rk4", None, n) for n in (32, 64, 128, 256, 512)]
    walls = {j: [] for j in jobs}
    procs = {j: [] for j in jobs}
    last = {}
    for rep in range(args.repeats):  # interleaved: every configuration once per repeat
        for j in jobs:
            code, method, tol, spr = j
            if code == "scipy":
                w, evals, pts = run(method, tol)
                wp, name = w, method
            else:
                w, wp, evals, pts, line = run_rotordem(args.rotordem, method, tol, spr)
                name = method if method != "automatic" else f"auto:{line['integrator']}"
            walls[j].append(w)
            procs[j].append(wp)
            last[j] = (name, evals, err(pts))
        print(f"  repeat {rep + 1}/{args.repeats} done", flush=True)
    med = lambda xs: sorted(xs)[len(xs) // 2]
    rows = []
    for j in jobs:
        code, method, tol, spr = j
        name, evals, e = last[j]
        rung = f"tol {tol:7.0e}" if tol is not None else f"{spr:4d} st/rev"
        w = med(walls[j])
        rows.append((code, name, "" if tol is None else tol, "" if spr is None else spr, w,
                     med(procs[j]), evals, e))
        extra = f" (process {med(procs[j]):6.3f} s)" if code == "rotordem" else ""
        print(f"  {code:8s} {name:10s} {rung:>12s}  wall {w:8.4f} s{extra}  evals/rev "
              f"{evals:7.1f}  Poincare error {e:9.3g} C", flush=True)
    os.makedirs(args.out, exist_ok=True)
    path = os.path.join(args.out, "scipy.csv")
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["code", "method", "tol", "steps_per_rev", "wall_s", "wall_process_s",
                    "evals_per_rev", "err_poincare"])
        w.writerows(rows)
    print("wrote", path)
    if not args.rotordem:
        return
    front_py = pareto([(r[7], r[4]) for r in rows if r[0] == "scipy"])
    fronts = {"all methods": pareto([(r[7], r[4]) for r in rows if r[0] == "rotordem"]),
              "automatic": pareto([(r[7], r[4]) for r in rows if r[1].startswith("auto:")])}
    fronts_proc = pareto([(r[7], r[5]) for r in rows if r[0] == "rotordem"])
    print(f"\n  equal-error speed-up of rotordem over scipy (per speed point, medians of "
          f"{args.repeats}, timed in this run):")
    for err_level in (1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8):
        tp = time_at(front_py, err_level)
        if not tp:
            continue
        parts = []
        for label, front in fronts.items():
            to = time_at(front, err_level)
            if to:
                parts.append(f"{label} {to * 1e3:7.2f} ms x{tp / to:5.0f}")
        tpp = time_at(fronts_proc, err_level)
        if tpp:
            parts.append(f"process (all) x{tp / tpp:4.0f}")
        if parts:
            print(f"    error {err_level:7.0e} C: scipy {tp:7.3f} s; rotordem " + "; ".join(parts))
    print("\n  each rotordem run against scipy's front at that run's own error (run wall; process):")
    for r in rows:
        if r[0] != "rotordem":
            continue
        tp = time_at(front_py, r[7])
        rung = f"tol {r[2]:g}" if r[2] != "" else f"{r[3]} steps/rev"
        if tp:
            print(f"    {r[1]:10s} {rung:14s} error {r[7]:9.3g} C: scipy {tp:7.3f} s, rotordem "
                  f"{r[4] * 1e3:7.2f} ms -> x{tp / r[4]:5.0f} (process x{tp / r[5]:4.0f})")
        else:
            print(f"    {r[1]:10s} {rung:14s} error {r[7]:9.3g} C: outside scipy's front")


if __name__ == "__main__":
    sys.exit(main())
