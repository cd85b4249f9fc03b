#!/usr/bin/python3
"""Draw a rotordem sweep: the bifurcation diagram and Poincare sections.

  plot_sweep.py SWEEP.h5|SWEEP.json --out-dir DIR [--speeds 3000,4600,...]
                [--plane x_y|x_vx|y_vy] [--element NAME] [--clearance C]

SWEEP is the HDF5 file of `rotordem sweep --out FILE.h5` or of the server
(GET /v1/jobs/{id}/result.h5), or the JSON summary (`rotordem sweep --out FILE.json`,
GET /v1/jobs/{id}/result): the JSON has the Poincare points but no orbits, so the sections are
drawn without the orbit behind them.

Writes DIR/bifurcation.png (the Poincare coordinate of the element against speed; colour and
marker by regime and period), DIR/poincare_<rpm>.png for each requested speed (the section over
the orbit when the file has it; in the x_y plane with equal axes and the clearance circle) and
DIR/sections.png (all requested speeds on one sheet). Coordinates are in units of the length
scale C the analysis used (the clearance of the element's bearing or contact; --clearance
overrides it), velocities in units of C times the running speed omega. A requested speed that is
not on the sweep's grid is replaced by the nearest one, with a note. Needs Debian's python3-h5py
(for HDF5 input) and python3-matplotlib.
"""
import argparse
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

PLANES = {"x_y": ("x", "y"), "x_vx": ("x", "vx"), "y_vy": ("y", "vy")}
HDF5_SIGNATURE = b"\x89HDF\r\n\x1a\n"
# Period-N gets its own colour and marker: 8 colours, and the marker moves on with every
# round of colours, so the first 64 periods all differ.
PERIOD_COLOURS = ["tab:blue", "tab:orange", "tab:purple", "tab:brown", "tab:pink", "tab:olive",
                  "tab:cyan", "navy"]
PERIOD_MARKERS = ["o", "s", "^", "D", "v", "P", "X", "*"]
REGIME_STYLES = {"quasi-periodic": ("tab:green", "."), "chaotic": ("tab:red", "."),
                 "diverged": ("black", "x"), "": ("tab:gray", "+")}
MIN_SPAN = 0.02  # [C] smallest axis span: a fixed point's 1e-14 scatter is not zoomed onto


def die(message):
    sys.exit(f"plot_sweep.py: {message}")


def text(value):
    return value.decode() if isinstance(value, bytes) else str(value)


def style(regime, period):
    """(colour, marker, legend label) of a speed."""
    if regime.startswith("period-") and period > 0:
        i = period - 1
        n = len(PERIOD_COLOURS)
        colour = PERIOD_COLOURS[i % n]
        marker = PERIOD_MARKERS[(i + i // n) % len(PERIOD_MARKERS)]
        return colour, marker, f"period-{period}"
    colour, marker = REGIME_STYLES.get(regime, REGIME_STYLES[""])
    return colour, marker, regime or "unclassified"


class Speed:
    """One speed of the sweep: its classification and how to read its series."""

    def __init__(self, k, rpm, regime, period, observed, scale, poincare, orbit=None):
        self.k, self.rpm, self.regime, self.period = k, rpm, regime, period
        self.observed, self.scale = observed, scale
        self.poincare = poincare  # element -> {"x": array, ...}
        self.orbit = orbit or (lambda element: None)
        self.lle = None
        self.zero_one_k = None


def load_hdf5(path):
    try:
        import h5py
    except ImportError:
        die("reading HDF5 needs h5py (Debian: apt-get install python3-h5py); or pass the JSON "
            "summary instead")
    f = h5py.File(path, "r")
    if "sweep" not in f:
        die(f"{path}: no /sweep group: a `rotordem simulate` file holds one run, not a sweep "
            f"(plot its /runs/0 with h5py)")
    sweep = f["sweep"]
    speeds = []
    regimes = [text(r) for r in sweep["regime"][()]]
    observed = [text(e) for e in sweep["observed_element"][()]]
    analysis = [json.loads(text(a)) for a in sweep["analysis_json"][()]]
    for k, rpm in enumerate(np.asarray(sweep["speed_rpm"], dtype=float)):
        group = f.get(f"runs/{k}/poincare")
        poincare = {name: {c: np.asarray(g[c]) for c in ("x", "y", "vx", "vy")}
                    for name, g in (group.items() if group is not None else [])}

        def orbit(element, k=k):
            g = f.get(f"runs/{k}/orbit/{element}")
            return None if g is None else {c: np.asarray(g[c]) for c in ("x", "y", "vx", "vy")}
        s = Speed(k, rpm, regimes[k], int(sweep["period"][k]), observed[k],
                  float(sweep["length_scale"][k]), poincare, orbit)
        evidence = analysis[k].get("evidence", {})
        s.lle, s.zero_one_k = evidence.get("lyapunov_per_revolution"), evidence.get("zero_one_k")
        speeds.append(s)
    return text(sweep.attrs.get("plane", "x_y")), speeds


def load_json(path):
    try:
        with open(path) as f:
            doc = json.load(f)
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as e:
        die(f"{path}: not a readable JSON document ({e})")
    if not isinstance(doc, dict) or not isinstance(doc.get("speeds"), list):
        hint = ""
        if isinstance(doc, dict) and ("scene" in doc or "elements" in doc):
            hint = ": this is a job or scene document; run it first (rotordem sweep JOB.json --out " \
                   "sweep.h5) and plot the result"
        elif isinstance(doc, dict) and "status" in doc:
            hint = ": this is one run (rotordem simulate), not a sweep"
        die(f"{path}: expected a sweep result with a \"speeds\" array (rotordem sweep --out "
            f"FILE.json, or GET /v1/jobs/{{id}}/result){hint}")
    speeds = []
    for k, s in enumerate(doc["speeds"]):
        poincare = {name: {c: np.array([np.nan if v is None else v for v in p.get(c, [])],
                                       dtype=float) for c in ("x", "y", "vx", "vy")}
                    for name, p in (s.get("poincare") or {}).items()}
        speed = Speed(k, float(s["rpm"]), s.get("regime") or "", int(s.get("period") or 0),
                      s.get("observed_element", ""), float(s.get("length_scale_m") or np.nan),
                      poincare)
        evidence = s.get("evidence") or {}
        speed.lle, speed.zero_one_k = evidence.get("lyapunov_per_revolution"), \
            evidence.get("zero_one_k")
        speeds.append(speed)
    return str(doc.get("plane", "x_y")), speeds


def load(path):
    try:
        with open(path, "rb") as f:
            head = f.read(8)
    except OSError as e:
        die(f"cannot read {path}: {e.strerror}")
    if head == HDF5_SIGNATURE:
        return load_hdf5(path)
    if head.lstrip()[:1] in (b"{", b"["):
        return load_json(path)
    die(f"{path}: neither an HDF5 file nor JSON")


def scaled(values, name, length, omega):
    return values / (length * omega) if name.startswith("v") else values / length


def axis_label(name, element):
    unit = "(C ω)" if name.startswith("v") else "C"
    return f"{name} / {unit} of {element} [1]"


def widen(ax, which, lo, hi):
    """Sets the limits of one axis to [lo, hi] widened to at least MIN_SPAN (no offset)."""
    centre, half = (lo + hi) / 2, max((hi - lo) / 2 * 1.08, MIN_SPAN / 2)
    (ax.set_xlim if which == "x" else ax.set_ylim)(centre - half, centre + half)


def finite_range(*arrays):
    values = np.concatenate([a[np.isfinite(a)] for a in arrays if a is not None and a.size])
    return (float(values.min()), float(values.max())) if values.size else (-1.0, 1.0)


def draw_section(ax, s, element, plane, clearance, legend=True):
    u_name, v_name = PLANES[plane]
    omega = s.rpm * np.pi / 30.0
    length = clearance or s.scale
    colour, marker, label = style(s.regime, s.period)
    us, vs = [], []
    orbit = s.orbit(element)
    if orbit is not None:
        u, v = scaled(orbit[u_name], u_name, length, omega), scaled(orbit[v_name], v_name, length,
                                                                    omega)
        ax.plot(u, v, "-", lw=0.6, color="0.45", zorder=2, label="orbit")
        us.append(u)
        vs.append(v)
    sec = s.poincare.get(element)
    if sec is not None:
        u, v = scaled(sec[u_name], u_name, length, omega), scaled(sec[v_name], v_name, length,
                                                                  omega)
        ax.plot(u, v, marker, ms=4, color=colour, ls="none", zorder=3,
                label=f"Poincaré section ({label}, {u.size} points)")
        us.append(u)
        vs.append(v)
    ax.set_title(f"{s.rpm:g} rpm, {element}: {s.regime or 'unclassified'}", fontsize=9)
    ax.set_xlabel(axis_label(u_name, element))
    ax.set_ylabel(axis_label(v_name, element))
    ax.ticklabel_format(useOffset=False)
    ax.grid(alpha=0.3)
    if plane == "x_y":
        angle = np.linspace(0.0, 2.0 * np.pi, 361)
        ax.plot(np.cos(angle), np.sin(angle), "--", lw=0.8, color="tab:red", zorder=1,
                label=f"clearance C = {length * 1e3:.4g} mm")
        lo, hi = finite_range(*us, *vs)
        r = max(1.05, abs(lo) * 1.05, abs(hi) * 1.05)
        ax.set_xlim(-r, r)
        ax.set_ylim(-r, r)
        ax.set_aspect("equal", adjustable="box")
    else:
        widen(ax, "x", *finite_range(*us))
        widen(ax, "y", *finite_range(*vs))
    if legend:
        ax.legend(loc="best", fontsize=7)


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("file", help="the sweep: HDF5 (.h5) or the JSON summary")
    ap.add_argument("--out-dir", required=True, help="directory for the PNG files")
    ap.add_argument("--speeds", default="",
                    help="comma list of speeds [rpm] for the section plots (nearest on the grid)")
    ap.add_argument("--plane", default="", choices=["", *PLANES],
                    help="section plane; default: the job's analysis plane")
    ap.add_argument("--element", default="",
                    help="element to draw; default: each speed's observed element")
    ap.add_argument("--clearance", type=float, default=0.0, metavar="C",
                    help="length scale C [m] for the coordinates; default: the analysis's "
                         "length scale of each speed")
    args = ap.parse_args()
    if args.clearance < 0 or not np.isfinite(args.clearance):
        die(f"--clearance: expected a length > 0 in metres, got {args.clearance}")
    try:
        wanted = [float(x) for x in args.speeds.split(",") if x.strip()]
    except ValueError:
        die(f"--speeds: expected a comma list of numbers, got \"{args.speeds}\"")

    job_plane, speeds = load(args.file)
    if not speeds:
        die(f"{args.file}: the sweep has no speeds")
    plane = args.plane or (job_plane if job_plane in PLANES else "x_y")
    u_name, _ = PLANES[plane]
    elements = {args.element or s.observed for s in speeds}
    if args.element and not any(args.element in s.poincare for s in speeds):
        known = sorted({e for s in speeds for e in s.poincare})
        die(f"--element: no Poincare section of \"{args.element}\" in {args.file}; "
            f"stored: {', '.join(known) or 'none'}")
    os.makedirs(args.out_dir, exist_ok=True)

    # ---- bifurcation diagram ----
    fig, ax = plt.subplots(figsize=(11, 5.5))
    drawn, all_u = set(), []
    for s in speeds:
        element = args.element or s.observed
        sec = s.poincare.get(element)
        if sec is None:
            continue
        length = args.clearance or s.scale
        u = scaled(sec[u_name], u_name, length, s.rpm * np.pi / 30.0)
        colour, marker, label = style(s.regime, s.period)
        ax.plot(np.full(u.shape, s.rpm), u, marker, ms=2.5, color=colour, ls="none", alpha=0.8,
                label=None if label in drawn else label)
        drawn.add(label)
        all_u.append(u)
    if not all_u:
        die(f"{args.file}: no Poincare sections of {', '.join(sorted(elements))} were stored "
            f"(the job's numerics.outputs.poincare_elements)")
    element_text = ", ".join(sorted(elements))
    scales = {args.clearance or s.scale for s in speeds}
    scale_text = f"C = {next(iter(scales)) * 1e3:.4g} mm" if len(scales) == 1 else "C per speed"
    ax.set_xlabel("shaft speed [rpm]")
    ax.set_ylabel(f"Poincaré {axis_label(u_name, element_text)}")
    ax.set_title(f"Bifurcation diagram of {element_text} ({scale_text}; "
                 f"{os.path.basename(args.file)})")
    ax.ticklabel_format(useOffset=False)
    widen(ax, "y", *finite_range(*all_u))

    def order(label):
        return (0, int(label.split("-")[1])) if label.startswith("period-") else (1, label)
    handles, labels = ax.get_legend_handles_labels()
    ranked = sorted(zip(labels, handles), key=lambda p: order(p[0]))
    ax.legend([h for _, h in ranked], [lab for lab, _ in ranked], loc="best", fontsize=8,
              markerscale=2.5, title="regime")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(args.out_dir, "bifurcation.png"), dpi=150)
    plt.close(fig)

    # ---- sections at the requested speeds ----
    grid = np.array([s.rpm for s in speeds])
    picks = []
    for rpm in wanted:
        k = int(np.argmin(np.abs(grid - rpm)))
        if abs(grid[k] - rpm) > 1e-6 * max(1.0, rpm):
            print(f"note: {rpm:g} rpm is not on the sweep's grid, using {grid[k]:g} rpm",
                  file=sys.stderr)
        if k not in picks:
            picks.append(k)
    if not picks:
        return
    cols = min(4, len(picks))
    rows = (len(picks) + cols - 1) // cols
    sheet, axes = plt.subplots(rows, cols, figsize=(4.3 * cols, 4.3 * rows), squeeze=False)
    for i, k in enumerate(picks):
        s = speeds[k]
        element = args.element or s.observed
        if element not in s.poincare:
            print(f"note: {s.rpm:g} rpm has no Poincare section of {element}", file=sys.stderr)
        single, sax = plt.subplots(figsize=(5.5, 5.5))
        draw_section(sax, s, element, plane, args.clearance)
        lle = "n/a" if s.lle is None else f"{s.lle:.3g} /rev"
        k01 = "n/a" if s.zero_one_k is None else f"{s.zero_one_k:.2f}"
        sax.text(0.02, 0.02, f"Lyapunov {lle}, 0-1 test K {k01}", transform=sax.transAxes,
                 fontsize=8)
        single.tight_layout()
        single.savefig(os.path.join(args.out_dir, f"poincare_{s.rpm:g}.png"), dpi=130)
        plt.close(single)
        draw_section(axes[i // cols][i % cols], s, element, plane, args.clearance,
                     legend=(i == 0))
    for j in range(len(picks), rows * cols):
        axes[j // cols][j % cols].axis("off")
    sheet.tight_layout()
    sheet.savefig(os.path.join(args.out_dir, "sections.png"), dpi=130)
    plt.close(sheet)


if __name__ == "__main__":
    main()
