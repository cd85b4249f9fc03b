#!/usr/bin/env python3
"""The light-journal rotor of issue 14 (tests/bench/scenes/light_journal_rotor.json and its
heavy_journal_rotor.json variant) written out in Python/scipy, and timed side by side with
rotordem in the same run.

Model (the same equations as rotordem's compiled scene, read from the scene file): a disk of
mass m_d at mid-span on two undamped bending links of stiffness k to two journals of mass m_j,
each in a Capone pi-film short bearing (core/forces/oil_film.h) with a fixed housing at the
origin; static unbalance m_u e on the disk (drive phase omega t), gravity on every mass.
State z = (x_d, y_d, x_l, y_l, x_r, y_r, and the six velocities). Started at rest at the bearing
centres; DISCARD revolutions discarded, KEEP Poincare sections kept (drive phase 0).

Error measure: max over the KEEP sections and the three bodies of |x|/C, |y|/C, |vx|/(C omega),
|vy|/(C omega) against a reference: rotordem's bdf at --ref-tol (1e-11) when --rotordem is given
(scipy Radau at 1e-12 needs many minutes in Python), else scipy Radau at rtol 1e-12. The floor
printed first is scipy LSODA at 1e-10 against that reference: the two codes' agreement.

Methods timed here in one run: scipy LSODA and BDF (finite-difference Jacobians, the default of
solve_ivp, as a Python user would write it) over a tolerance ladder, and `rotordem simulate
--integrator bdf` (and automatic) over the same ladder, each a fresh process; rotordem's time is
its own wall_time_s (the run, not the process start) and the process wall time is printed too.

  PYTHONPATH=/opt/scipy-root/usr/lib/python3/dist-packages \\
  LD_LIBRARY_PATH=/opt/scipy-root/usr/lib/x86_64-linux-gnu \\
    /usr/bin/python3 tests/bench/scipy_light_journal.py --rotordem build/release/server/rotordem \\
      --scene light --rpm 12000 --out tests/bench/results
"""
import argparse
import csv
import json
import math
import os
import subprocess
import sys
import tempfile
import time

import numpy as np
from scipy.integrate import solve_ivp

HERE = os.path.dirname(os.path.abspath(__file__))
SCENES = {"light": os.path.join(HERE, "scenes", "light_journal_rotor.json"),
          "heavy": os.path.join(HERE, "scenes", "heavy_journal_rotor.json")}
EPS_MAX = 0.99  # the scene's max_film_eccentricity (rotordem's default)


def load(path):
    s = json.load(open(path))
    el = {e["name"]: e for e in s["elements"]}
    links = s["bending_links"]
    b = s["bearings"][0]
    for other in s["bearings"][1:]:
        assert all(other[k] == b[k] for k in ("length", "diameter", "clearance", "viscosity"))
    u = s["unbalances"][0]
    assert u["element"] == "disk" and u.get("phase", 0.0) == 0.0
    assert all(l["damping"] == 0.0 for l in links) and links[0]["stiffness"] == links[1]["stiffness"]
    return dict(md=el["disk"]["mass"], mj=el["journal_left"]["mass"],
                k=links[0]["stiffness"], R=0.5 * b["diameter"], L=b["length"],
                C=b["clearance"], mu=b["viscosity"], me=u["mass"] * u["eccentricity"],
                g=-s["gravity"][1])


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


def make_rhs(p, omega):
    C, k, md, mj, me, grav = p["C"], p["k"], p["md"], p["mj"], p["me"], p["g"]
    ff = p["mu"] * p["R"] * p["L"] ** 3 / (4.0 * C * C)

    def film(X, Y, VX, VY):
        x, y = X / C, Y / C
        eps = math.hypot(x, y)
        if eps > EPS_MAX:
            x, y = x * EPS_MAX / eps, y * EPS_MAX / eps
        fx, fy = capone(x, y, omega * x - 2.0 * VY / C, omega * y + 2.0 * VX / C)
        return ff * fx, ff * fy

    def rhs(t, z):
        xd, yd, xl, yl, xr, yr, vxd, vyd, vxl, vyl, vxr, vyr = z
        c, s = math.cos(omega * t), math.sin(omega * t)
        w2 = omega * omega
        fxl, fyl = film(xl, yl, vxl, vyl)
        fxr, fyr = film(xr, yr, vxr, vyr)
        axd = (-k * (xd - xl) - k * (xd - xr) + me * w2 * c) / md
        ayd = (-k * (yd - yl) - k * (yd - yr) + me * w2 * s) / md - grav
        axl = (-k * (xl - xd) + fxl) / mj
        ayl = (-k * (yl - yd) + fyl) / mj - grav
        axr = (-k * (xr - xd) + fxr) / mj
        ayr = (-k * (yr - yd) + fyr) / mj - grav
        return [vxd, vyd, vxl, vyl, vxr, vyr, axd, ayd, axl, ayl, axr, ayr]

    return rhs


def fastest_eigenvalue(p, omega, rhs):
    """Eigenvalue of largest magnitude of the Jacobian at rest at the bearing centres (central
    differences): the film damping over the journal mass."""
    z0 = np.zeros(12)
    n = 12
    jac = np.zeros((n, n))
    for j in range(n):
        h = 1e-9 * (p["C"] if j < 6 else p["C"] * omega)
        zp, zm = z0.copy(), z0.copy()
        zp[j] += h
        zm[j] -= h
        jac[:, j] = (np.array(rhs(0.0, zp)) - np.array(rhs(0.0, zm))) / (2 * h)
    ev = np.linalg.eigvals(jac)
    return ev[np.argmax(np.abs(ev))]


def run_scipy(p, rpm, method, tol, discard, keep):
    omega = rpm * math.pi / 30.0
    period = 2 * math.pi / omega
    C = p["C"]
    t_sec = period * np.arange(discard, discard + keep)
    atol = np.array([tol * C] * 6 + [tol * C * omega] * 6)
    t0 = time.perf_counter()
    sol = solve_ivp(make_rhs(p, omega), (0.0, t_sec[-1]), np.zeros(12), method=method,
                    rtol=max(tol, 1e-12), atol=atol, t_eval=t_sec)
    wall = time.perf_counter() - t0
    if sol.status != 0 or sol.y.shape[1] != keep:
        return wall, float("nan"), None
    pts = np.concatenate([sol.y[:6].T / C, sol.y[6:].T / (C * omega)], axis=1)
    return wall, sol.nfev / (discard + keep), pts


def run_rotordem(binary, scene, rpm, integrator, tol, discard, keep, C):
    omega = rpm * math.pi / 30.0
    with tempfile.TemporaryDirectory() as d:
        out = os.path.join(d, "r.json")
        cmd = [binary, "simulate", scene, "--rpm", str(rpm), "--integrator", integrator,
               "--tolerance", str(tol), "--discard", str(discard), "--revolutions", str(keep),
               "--orbit", "none", "--poincare", "disk,journal_left,journal_right",
               "--no-contacts", "--no-bearings", "--out", out]
        t0 = time.perf_counter()
        proc = subprocess.run(cmd, capture_output=True, text=True)
        wall_process = time.perf_counter() - t0
        line = json.loads(proc.stdout.strip().splitlines()[-1]) if proc.stdout.strip() else {}
        if proc.returncode != 0 or line.get("status") != "completed":
            return dict(wall=line.get("wall_time_s", wall_process), wall_process=wall_process,
                        pts=None, line=line, stderr=proc.stderr[-500:])
        series = json.load(open(out))["series"]["poincare"]
        cols = []
        for q in ("x", "y"):
            for e in ("disk", "journal_left", "journal_right"):
                cols.append(np.array(series[e][q]["values"]) / C)
        for q in ("vx", "vy"):
            for e in ("disk", "journal_left", "journal_right"):
                cols.append(np.array(series[e][q]["values"]) / (C * omega))
        pts = np.stack(cols, axis=1)
        # scipy's column order: x_d, y_d, x_l, y_l, x_r, y_r, then velocities
        order = [0, 3, 1, 4, 2, 5, 6, 9, 7, 10, 8, 11]
        pts = pts[:, order]
        return dict(wall=line["wall_time_s"], wall_process=wall_process, pts=pts[-keep:], line=line)


def err(a, b):
    if a is None or b is None or a.shape != b.shape:
        return float("nan")
    return float(np.max(np.abs(a - b)))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--scene", choices=sorted(SCENES), default="light")
    ap.add_argument("--rpm", type=float, default=12000.0)
    ap.add_argument("--discard", type=int, default=268)
    ap.add_argument("--keep", type=int, default=32)
    ap.add_argument("--rotordem", default="")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--tols", default="1e-4,1e-5,1e-6,1e-7,1e-8")
    ap.add_argument("--out", default="")
    ap.add_argument("--ref-tol", type=float, default=1e-11)
    args = ap.parse_args()
    p = load(SCENES[args.scene])
    omega = args.rpm * math.pi / 30.0
    lam = fastest_eigenvalue(p, omega, make_rhs(p, omega))
    print(f"{args.scene} journal rotor at {args.rpm:.0f} rpm: fastest eigenvalue at the bearing "
          f"centres {lam.real:.3e} {lam.imag:+.3e}i 1/s "
          f"({abs(lam) * 2 * math.pi / omega:.3e} per revolution)", flush=True)
    tols = [float(t) for t in args.tols.split(",")]
    rows = []
    if args.rotordem:
        ref = run_rotordem(args.rotordem, SCENES[args.scene], args.rpm, "bdf", args.ref_tol,
                           args.discard, args.keep, p["C"])["pts"]
        _, _, check = run_scipy(p, args.rpm, "LSODA", 1e-10, args.discard, args.keep)
        print(f"  floor: scipy LSODA 1e-10 vs rotordem bdf {args.ref_tol:g}: {err(check, ref):.3g} "
              f"(units of C)", flush=True)
    else:
        _, _, ref = run_scipy(p, args.rpm, "Radau", 1e-12, args.discard, args.keep)
    med = lambda xs: sorted(xs)[len(xs) // 2]
    # Interleaved: each tolerance runs scipy and rotordem back to back, repeats alternate, so
    # that the machine's load hits both alike.
    for tol in tols:
        for method in ("LSODA", "BDF"):
            walls, pts, evals = [], None, float("nan")
            for _ in range(args.repeats):
                w, evals, pts = run_scipy(p, args.rpm, method, tol, args.discard, args.keep)
                walls.append(w)
            rows.append(("scipy", method, tol, med(walls), evals, err(pts, ref), ""))
            print(f"  scipy    {method:9s} tol {tol:7.0e}  wall {med(walls):8.3f} s  "
                  f"evals/rev {evals:8.1f}  Poincare error {err(pts, ref):9.3g} C", flush=True)
        if args.rotordem:
            for integ in ("bdf", "automatic"):
                walls, procs, r = [], [], None
                for _ in range(args.repeats):
                    r = run_rotordem(args.rotordem, SCENES[args.scene], args.rpm, integ, tol,
                                     args.discard, args.keep, p["C"])
                    walls.append(r["wall"])
                    procs.append(r["wall_process"])
                line = r["line"]
                status = line.get("status", "failed")
                evals = line.get("force_evaluations", float("nan"))
                name = integ if integ == "bdf" else f"auto:{line.get('integrator', '?')}"
                rows.append(("rotordem", name, tol, med(walls), evals, err(r["pts"], ref), status))
                print(f"  rotordem {name:9s} tol {tol:7.0e}  wall {med(walls):8.3f} s "
                      f"(process {med(procs):6.3f} s)  Poincare error {err(r['pts'], ref):9.3g} C"
                      f"  {status}", flush=True)
    if args.out:
        path = os.path.join(args.out, f"scipy_{args.scene}_journal_{int(args.rpm)}.csv")
        with open(path, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["code", "method", "tol", "wall_s", "evals", "err_poincare", "status"])
            w.writerows(rows)
        print("wrote", path)


if __name__ == "__main__":
    sys.exit(main())
