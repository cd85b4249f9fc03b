#!/usr/bin/python3
"""Draw a rotordem sweep (HDF5 from `rotordem sweep --out FILE.h5` or the server's result.h5).

  plot_sweep.py SWEEP.h5 --out-dir DIR [--speeds 3000,4600,...] [--plane x_y|x_vx|y_vy]
                [--element NAME] [--clearance C]

Writes DIR/bifurcation.png (the observed element's Poincare coordinate against speed, coloured
by regime), DIR/poincare_<rpm>.png for each requested speed (the Poincare section in the
plane, over the orbit when it was stored) and DIR/sections.png (all requested speeds on one
sheet). Coordinates are shown in units of the length scale the analysis used (the bearing
clearance C for a journal). Needs Debian's python3-h5py and python3-matplotlib.
"""
import argparse
import json
import os
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

PLANES = {"x_y": ("x", "y"), "x_vx": ("x", "vx"), "y_vy": ("y", "vy")}
COLOURS = {"period": "tab:blue", "quasi-periodic": "tab:green", "chaotic": "tab:red",
           "diverged": "black", "": "tab:gray"}


def regime_colour(regime):
    if regime.startswith("period-"):
        return COLOURS["period"]
    return COLOURS.get(regime, "tab:gray")


def text(value):
    return value.decode() if isinstance(value, bytes) else str(value)


def load(path):
    f = h5py.File(path, "r")
    if "sweep" not in f:
        sys.exit(f"{path}: no /sweep group (is it a sweep file?)")
    sweep = f["sweep"]
    speeds = np.asarray(sweep["speed_rpm"])
    regimes = [text(r) for r in sweep["regime"][()]]
    observed = [text(e) for e in sweep["observed_element"][()]]
    scale = np.asarray(sweep["length_scale"])
    return f, speeds, regimes, observed, scale


def scaled(values, name, length, omega):
    return values / (length * omega) if name.startswith("v") else values / length


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("file")
    ap.add_argument("--out-dir", required=True)
    ap.add_argument("--speeds", default="", help="comma list of rpm for the section plots")
    ap.add_argument("--plane", default="", choices=["", *PLANES], help="default: the job's plane")
    ap.add_argument("--element", default="", help="default: each speed's observed element")
    args = ap.parse_args()

    f, speeds, regimes, observed, scale = load(args.file)
    plane = args.plane or text(f["sweep"].attrs.get("plane", "x_y"))
    u_name, v_name = PLANES[plane]
    os.makedirs(args.out_dir, exist_ok=True)

    # ---- bifurcation diagram: u coordinate of every Poincare point against speed ----
    fig, ax = plt.subplots(figsize=(11, 5))
    for k, rpm in enumerate(speeds):
        element = args.element or observed[k]
        group = f[f"runs/{k}/poincare/{element}"] if f"runs/{k}/poincare/{element}" in f else None
        if group is None:
            continue
        omega = rpm * np.pi / 30.0
        u = scaled(np.asarray(group[u_name]), u_name, scale[k], omega)
        ax.plot(np.full(u.shape, rpm), u, ",", color=regime_colour(regimes[k]), alpha=0.8)
    for label, colour in [("period-N", COLOURS["period"]), ("quasi-periodic", COLOURS["quasi-periodic"]),
                          ("chaotic", COLOURS["chaotic"]), ("diverged", COLOURS["diverged"])]:
        ax.plot([], [], "s", color=colour, label=label)
    ax.set_xlabel("speed [rpm]")
    ax.set_ylabel(f"Poincare {u_name} / {'C omega' if u_name.startswith('v') else 'C'}")
    ax.set_title(f"Bifurcation diagram ({os.path.basename(args.file)})")
    ax.legend(loc="best", fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(args.out_dir, "bifurcation.png"), dpi=150)
    plt.close(fig)

    # ---- sections at the requested speeds ----
    wanted = [float(s) for s in args.speeds.split(",") if s.strip()]
    picks = []
    for rpm in wanted:
        k = int(np.argmin(np.abs(speeds - rpm)))
        if abs(speeds[k] - rpm) > 1e-6 * max(1.0, rpm):
            print(f"note: {rpm} rpm not in the sweep, using {speeds[k]} rpm", file=sys.stderr)
        picks.append(k)
    if not picks:
        return
    cols = min(4, len(picks))
    rows = (len(picks) + cols - 1) // cols
    sheet, axes = plt.subplots(rows, cols, figsize=(4 * cols, 4 * rows), squeeze=False)
    for i, k in enumerate(picks):
        rpm = speeds[k]
        element = args.element or observed[k]
        omega = rpm * np.pi / 30.0
        analysis = json.loads(text(f["sweep/analysis_json"][k]))
        title = f"{rpm:g} rpm: {regimes[k] or 'unclassified'}"
        single, sax = plt.subplots(figsize=(5, 5))
        for target in (single.axes[0], axes[i // cols][i % cols]):
            orbit = f.get(f"runs/{k}/orbit/{element}")
            if orbit is not None:
                target.plot(scaled(np.asarray(orbit[u_name]), u_name, scale[k], omega),
                            scaled(np.asarray(orbit[v_name]), v_name, scale[k], omega),
                            "-", lw=0.3, color="0.7")
            sec = f[f"runs/{k}/poincare/{element}"]
            target.plot(scaled(np.asarray(sec[u_name]), u_name, scale[k], omega),
                        scaled(np.asarray(sec[v_name]), v_name, scale[k], omega),
                        ".", ms=3, color=regime_colour(regimes[k]))
            target.set_title(title, fontsize=9)
            target.set_xlabel(u_name)
            target.set_ylabel(v_name)
            target.grid(alpha=0.3)
        lle = analysis["evidence"].get("lyapunov_per_revolution")
        kk = analysis["evidence"].get("zero_one_k")
        single.axes[0].text(0.02, 0.02, f"LLE {lle if lle is None else f'{lle:.3g}'} /rev, K {kk if kk is None else f'{kk:.2f}'}",
                            transform=single.axes[0].transAxes, fontsize=8)
        single.tight_layout()
        single.savefig(os.path.join(args.out_dir, f"poincare_{rpm:g}.png"), dpi=130)
        plt.close(single)
    for j in range(len(picks), rows * cols):
        axes[j // cols][j % cols].axis("off")
    sheet.tight_layout()
    sheet.savefig(os.path.join(args.out_dir, "sections.png"), dpi=130)
    plt.close(sheet)


if __name__ == "__main__":
    main()
