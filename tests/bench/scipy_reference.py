#!/usr/bin/env python3
"""A straightforward Python/scipy implementation of the same model as the bench scene oil_p1:
the rigid Adiletta rotor (M = 16.69 kg, "Jeffcott in short bearings") in two Capone pi-film
short bearings, static unbalance, gravity, 3000 rpm, from the bearing centre at rest; 400
revolutions discarded, 32 Poincare points kept (drive phase 0).

For a ladder of tolerances of solve_ivp (RK45 and DOP853) it measures the wall time of one
speed point and the Poincare error against its own very tight run (DOP853, rtol 1e-13), in units
of the clearance (positions / C, velocities / (C omega)), and writes results/scipy.csv.
With --compare it reads results/wp_oil_p1.csv (work_precision scenes) and prints, at equal
Poincare error, how much faster rotordem is.

scipy: see scripts/fetch_scipy.sh (Debian's python3-scipy unpacked, not installed):
  PYTHONPATH=/opt/scipy-root/usr/lib/python3/dist-packages python3 tests/bench/scipy_reference.py
"""
import argparse
import csv
import math
import os
import sys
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
    ap.add_argument("--out", default=os.path.join(os.path.dirname(__file__), "results"))
    ap.add_argument("--compare", action="store_true")
    ap.add_argument("--repeats", type=int, default=1)
    args = ap.parse_args()
    _, _, ref = run("DOP853", 1e-13)
    rows = []
    for method, tols in (("RK45", (1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8)),
                         ("DOP853", (1e-4, 1e-6, 1e-8, 1e-10))):
        for tol in tols:
            walls = []
            for _ in range(args.repeats):
                wall, evals, pts = run(method, tol)
                walls.append(wall)
            err = float(np.max(np.abs(pts - ref)))
            wall = sorted(walls)[len(walls) // 2]
            rows.append((method, tol, wall, evals, err))
            print(f"  scipy {method:6s} tol {tol:7.0e}  wall {wall:8.3f} s  evals/rev {evals:7.1f}  "
                  f"Poincare error {err:9.3g} C", flush=True)
    path = os.path.join(args.out, "scipy.csv")
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["method", "tol", "wall_s", "evals_per_rev", "err_poincare"])
        w.writerows(rows)
    if not args.compare:
        return
    ours = []
    with open(os.path.join(args.out, "wp_oil_p1.csv")) as f:
        for r in csv.DictReader(f):
            if r["status"] == "completed" and r["method"] != "floor":
                ours.append((float(r["err_poincare"]), float(r["wall_s"])))
    front_ours = pareto(ours)
    front_py = pareto([(e, t) for _, _, t, _, e in rows])
    print("\n  equal-error speed-up of rotordem over scipy (per speed point):")
    for err in (1e-3, 1e-4, 1e-5, 1e-6, 1e-7):
        tp, to = time_at(front_py, err), time_at(front_ours, err)
        if tp and to:
            print(f"    error {err:7.0e} C: scipy {tp:8.3f} s, rotordem {to * 1e3:8.2f} ms -> x{tp / to:6.0f}")


if __name__ == "__main__":
    sys.exit(main())
