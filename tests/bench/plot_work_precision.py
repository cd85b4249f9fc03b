#!/usr/bin/env python3
"""Work-precision plots (PNG) and Markdown tables from the CSVs of work_precision.

  python3 tests/bench/plot_work_precision.py [results-dir]

Needs Debian's python3-matplotlib (system python3). For each results/wp_SCENE.csv it writes
results/wp_SCENE.png (Poincare error against wall time and against force evaluations per
revolution, one line per method, the reference's own disagreement as the floor) and appends the
scene's table to results/work_precision.md.
"""
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

# colour, marker, nominal order p (error ~ N^-p in force evaluations per revolution; bdf's
# order varies from 1 to 5 within a run, so it gets no slope).
STYLE = {
    "central_difference": ("tab:gray", "v", 1),  # first order with velocity-dependent forces
    "leapfrog": ("tab:blue", "o", 2),
    "rk4": ("tab:green", "s", 4),
    "dopri5": ("tab:red", "^", 5),
    "bdf": ("tab:purple", "D", None),
    # multi_span only: the Craig-Bampton reduced shaft (--shaft-reduction), one point per cutoff;
    # its error is the reduction's model error against the full model's reference.
    "craig_bampton": ("tab:orange", "P", None),
}
ORDER_LABEL = {"central_difference": "1", "leapfrog": "2", "rk4": "4", "dopri5": "5(4)",
               "bdf": "1-5, variable",
               "craig_bampton": "reduced model, by cutoff"}


def num(x):
    try:
        v = float(x)
        return v if math.isfinite(v) else None
    except ValueError:
        return None


def fmt(x, digits=3):
    v = num(x)
    return "–" if v is None else f"{v:.{digits}g}"


def plot_scene(path, out_dir, md):
    rows = list(csv.DictReader(open(path)))
    scene = rows[0]["scene"]
    floor = next((r for r in rows if r["method"] == "floor"), None)
    chaotic = scene == "chaotic"
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for method, (color, marker, order) in STYLE.items():
        pts = [r for r in rows if r["method"] == method and r["status"] == "completed"
               and num(r["err_poincare"]) and "auto-step" not in r["setting"]]
        if not pts:
            continue
        for ax, key in zip(axes, ("wall_s", "evals_per_rev")):
            ax.loglog([num(r[key]) for r in pts], [num(r["err_poincare"]) for r in pts],
                      marker=marker, color=color, label=f"{method} ({ORDER_LABEL[method]})" if method == "craig_bampton" else f"{method} (order {ORDER_LABEL[method]})")
        # The nominal order as a thin dashed slope through the method's first point, over a
        # decade of evaluations: a ladder that runs parallel to it converges at its order.
        n0, e0 = num(pts[0]["evals_per_rev"]), num(pts[0]["err_poincare"])
        if n0 and e0 and order and not chaotic:
            axes[1].loglog([n0, 10 * n0], [e0, e0 * 10.0 ** (-order)], color=color,
                           linestyle="--", linewidth=0.8, alpha=0.6)
        auto = [r for r in rows if r["method"] == method and "auto-step" in r["setting"]
                and r["status"] == "completed" and num(r["err_poincare"])]
        for r in auto:
            for ax, key in zip(axes, ("wall_s", "evals_per_rev")):
                ax.loglog([num(r[key])], [num(r["err_poincare"])], marker=marker, color=color,
                          markerfacecolor="none", markersize=11)
    for r in rows:
        if r["method"].endswith("(auto)") and num(r["err_poincare"]):
            for ax, key in zip(axes, ("wall_s", "evals_per_rev")):
                ax.loglog([num(r[key])], [num(r["err_poincare"])], marker="*", color="k",
                          markersize=14, linestyle="none", label=f"automatic ({r['method'][:-6]})")
    if floor and num(floor["err_poincare"]):
        for ax in axes:
            ax.axhline(num(floor["err_poincare"]), color="k", linestyle=":", label="reference floor")
    ylabel = "sliced W1 of Poincare clouds [C]" if chaotic else "Poincare error (max, last 16) [C]"
    axes[0].set_xlabel("wall time per run [s] (median of repeats)")
    axes[1].set_xlabel("force evaluations per revolution")
    for ax in axes:
        ax.set_ylabel(ylabel)
        ax.grid(True, which="both", alpha=0.3)
    axes[1].legend(fontsize=8)
    fig.suptitle(f"{scene}: work-precision (hollow: automatic step of the method; *: integrator automatic)")
    fig.tight_layout()
    # Named after the CSV (wp_multi_span_stiff.csv and wp_multi_span.csv share a scene).
    stem = os.path.splitext(os.path.basename(path))[0]
    fig.savefig(os.path.join(out_dir, f"{stem}.png"), dpi=90)
    plt.close(fig)

    md.write(f"\n### {scene} (`{os.path.basename(path)}`)\n\n")
    if floor:
        md.write(f"Reference floor ({floor['setting']}): Poincare {fmt(floor['err_poincare'])}, "
                 f"amplitude {fmt(floor['err_amplitude'])}, peak force {fmt(floor['err_peak_force'])}, "
                 f"impulse {fmt(floor['err_impulse'])}. {floor['note']}\n\n")
    md.write("| method | setting | steps/rev | evals/rev | wall [s] | Poincare [C] | amplitude (rel) "
             "| peak force (rel) | impulse/impact (rel) | note |\n|---|---|---|---|---|---|---|---|---|---|\n")
    for r in rows:
        if r["method"] == "floor":
            continue
        note = r["note"] if r["status"] == "completed" else r["status"] + ": " + r["note"]
        md.write(f"| {r['method']} | {r['setting']} | {fmt(r['steps_per_rev'], 4)} | "
                 f"{fmt(r['evals_per_rev'], 4)} | {fmt(r['wall_s'])} | {fmt(r['err_poincare'])} | "
                 f"{fmt(r['err_amplitude'])} | {fmt(r['err_peak_force'])} | {fmt(r['err_impulse'])} | "
                 f"{note} |\n")


def main():
    out_dir = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "results")
    with open(os.path.join(out_dir, "work_precision.md"), "w") as md:
        md.write("# Work-precision tables (generated by plot_work_precision.py)\n")
        for name in sorted(os.listdir(out_dir)):
            if name.startswith("wp_") and name.endswith(".csv"):
                plot_scene(os.path.join(out_dir, name), out_dir, md)


if __name__ == "__main__":
    main()
