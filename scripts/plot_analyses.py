#!/usr/bin/env python3
"""The README's figures of the three speed-range analyses on the bundled Adiletta rig: the
continued synchronous and period-2 branches (rotordem continue), the Campbell diagram (rotordem
modes --rpm) and a run-up / coast-down (rotordem runup: Bode, polar and waterfall). Runs the
binary, then plots with matplotlib into docs/figures/.

    /usr/bin/python3 scripts/plot_analyses.py --rotordem build/relwithdebinfo/server/rotordem
"""

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
RIG = os.path.join(ROOT, "api", "examples", "adiletta_rig.json")


def run(binary, args, tmp, name):
    out = os.path.join(tmp, name + ".json")
    cmd = [binary] + args + ["--out", out] if args[0] != "modes" else [binary] + args
    if args[0] == "modes":
        with open(out, "w") as f:
            subprocess.run(cmd + ["--json"], stdout=f, check=True)
    else:
        subprocess.run(cmd, check=True)
    with open(out) as f:
        return json.load(f)


def segments(points, key):
    """Consecutive runs of equal stability: [(stable, [speed], [value])]."""
    runs = []
    for p in points:
        s = p["stable"]
        if not runs or runs[-1][0] != s:
            if runs:  # share the boundary point so the curve is continuous
                runs.append((s, [runs[-1][1][-1]], [runs[-1][2][-1]]))
            else:
                runs.append((s, [], []))
        runs[-1][1].append(p["speed_rpm"])
        runs[-1][2].append(key(p))
    return runs


def plot_continuation(p1, p2, path):
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for branch, colour, label, dy in ((p1, "C0", "period 1", -22), (p2, "C3", "period 2", 8)):
        first = {True: True, False: True}
        for stable, x, y in segments(branch["branch"], lambda p: p["peak_eccentricity_ratio"][0]):
            ax.plot(x, y, colour, linestyle="-" if stable else "--", linewidth=1.6 if stable else 1.0,
                    label=("%s, %s" % (label, "stable" if stable else "unstable"))
                    if first[stable] else None)
            first[stable] = False
        marks = {"period_doubling": "o", "fold": "s", "neimark_sacker": "^"}
        for b in branch["bifurcations"]:
            near = min(branch["branch"], key=lambda p: abs(p["speed_rpm"] - b["speed_rpm"]))
            ax.plot(b["speed_rpm"], near["peak_eccentricity_ratio"][0], marks[b["type"]],
                    color="k", markersize=6)
            ax.annotate("%s\n%.2f rpm" % (b["type"].replace("_", " "), b["speed_rpm"]),
                        (b["speed_rpm"], near["peak_eccentricity_ratio"][0]),
                        textcoords="offset points", xytext=(6, dy), fontsize=7)
    ax.set_xlabel("speed [rpm]")
    ax.set_ylabel("largest eccentricity ratio e/C of %s [1]" % p1["bearings"][0])
    ax.set_title("Adiletta rig: continued periodic orbits (rotordem continue)")
    ax.legend(fontsize=8, loc="upper left")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_campbell(doc, path):
    c = doc["campbell"]
    fig, ax = plt.subplots(figsize=(8, 4.5))
    speeds = [s["speed_rpm"] for s in c["speeds"]]
    num = max(len(s["modes"]) for s in c["speeds"])
    for k in range(num):
        for whirl, marker in (("forward", "^"), ("backward", "v")):
            x = [s["speed_rpm"] for s in c["speeds"] if len(s["modes"]) > k and s["modes"][k]["whirl"] == whirl]
            y = [s["modes"][k]["frequency_hz"] for s in c["speeds"] if len(s["modes"]) > k and s["modes"][k]["whirl"] == whirl]
            st = [s["modes"][k]["stable"] for s in c["speeds"] if len(s["modes"]) > k and s["modes"][k]["whirl"] == whirl]
            ax.scatter(x, y, marker=marker, s=14, c=["C0" if v else "C3" for v in st])
    for whirl, marker in (("forward", "^"), ("backward", "v")):
        ax.scatter([], [], marker=marker, s=14, c="C0", label="%s whirl" % whirl)
    for order in c["orders"]:
        ax.plot([speeds[0], speeds[-1]], [order * speeds[0] / 60, order * speeds[-1] / 60], "k:",
                linewidth=0.8)
        ax.annotate("%gX" % order, (speeds[-1], order * speeds[-1] / 60), fontsize=8)
    for cs in c["critical_speeds"]:
        ax.plot(cs["speed_rpm"], cs["frequency_hz"], "ko", markersize=4)
    t = c["stability_threshold"]
    if t:
        ax.axvline(t["speed_rpm"], color="C3", linewidth=0.8)
        ax.annotate("threshold %.1f rpm\nwhirl ratio %.3f" % (t["speed_rpm"], t["whirl_ratio"]),
                    (t["speed_rpm"], 0.0), xycoords=("data", "axes fraction"), xytext=(-115, 12),
                    textcoords="offset points", fontsize=8)
    ax.set_xlabel("speed [rpm]")
    ax.set_ylabel("damped natural frequency [Hz]")
    ax.set_title("Adiletta rig: Campbell diagram (blue stable, red unstable; dots: critical speeds)")
    ax.legend(fontsize=8, loc="upper left")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def track(doc, channel, order):
    for t in doc["order_tracks"]:
        if t["channel"] == channel and t["order"] == order:
            return t
    raise KeyError((channel, order))


def unwrap(deg):
    out = []
    for d in deg:
        if out:
            while d - out[-1] > 180:
                d -= 360
            while d - out[-1] < -180:
                d += 360
        out.append(d)
    return out


def plot_bode_polar(up, down, path):
    fig = plt.figure(figsize=(11, 6))
    amp = fig.add_subplot(2, 2, 1)
    pha = fig.add_subplot(2, 2, 3, sharex=amp)
    pol = fig.add_subplot(1, 2, 2)
    for doc, style, label in ((up, "-", "run-up %+g rpm/s" % up["rate_rpm_per_s"]),
                              (down, "--", "coast-down %+g rpm/s" % down["rate_rpm_per_s"])):
        speed = doc["windows"]["speed_rpm"]
        for order, colour in ((1.0, "C0"), (0.5, "C1")):
            t = track(doc, "rotor.x", order)
            amp.plot(speed, [a * 1e6 for a in t["amplitude_m"]], colour, linestyle=style,
                     linewidth=1, label="%gX, %s" % (order, label))
            if order == 1.0:
                pha.plot(speed, unwrap(t["phase_deg"]), colour, linestyle=style, linewidth=1)
                re = [a * 1e6 * math.cos(math.radians(p)) for a, p in zip(t["amplitude_m"], t["phase_deg"])]
                im = [a * 1e6 * math.sin(math.radians(p)) for a, p in zip(t["amplitude_m"], t["phase_deg"])]
                pol.plot(re, im, colour if style == "-" else "C2", linestyle=style, linewidth=1,
                         label="1X, " + label)
    amp.set_ylabel("rotor x amplitude [µm]")
    amp.legend(fontsize=7)
    amp.grid(alpha=0.3)
    pha.set_ylabel("1X phase [deg]\n(x ~ A cos(φ + phase))")
    pha.set_xlabel("speed [rpm]")
    pha.grid(alpha=0.3)
    pol.set_aspect("equal")
    pol.set_xlabel("1X real part [µm]")
    pol.set_ylabel("1X imaginary part [µm]")
    pol.set_title("polar (Nyquist) plot of the 1X of rotor x")
    pol.legend(fontsize=7)
    pol.grid(alpha=0.3)
    fig.suptitle("Adiletta rig, rotordem runup: order tracking (Bode and polar)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_waterfall(doc, path):
    c = doc["channels"].index("rotor.x")
    orders = doc["waterfall"]["orders"]
    speeds = doc["windows"]["speed_rpm"]
    spectra = [w[c] for w in doc["waterfall"]["amplitude_m"]]
    peak = max(max(s[1:]) for s in spectra)
    fig, ax = plt.subplots(figsize=(8, 5))
    xs, ys, cs = [], [], []
    for speed, s in zip(speeds, spectra):
        for k, a in zip(orders, s):
            if k > 0 and a > 1e-3 * peak:
                xs.append(speed)
                ys.append(k * speed / 60.0)
                cs.append(math.log10(a * 1e6))
    sc = ax.scatter(xs, ys, c=cs, s=4, cmap="viridis")
    fig.colorbar(sc, ax=ax, label="log10 amplitude of rotor x [µm]")
    for order in (0.5, 1.0, 2.0):
        ax.plot([speeds[0], speeds[-1]], [order * speeds[0] / 60, order * speeds[-1] / 60], "w:",
                linewidth=0.6)
    ax.set_xlabel("speed [rpm]")
    ax.set_ylabel("frequency [Hz]")
    ax.set_title("Adiletta rig run-up %+g rpm/s: waterfall (order spectra per %d-revolution window)"
                 % (doc["rate_rpm_per_s"], doc["method"]["window_revolutions"]), fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rotordem", default=os.path.join(ROOT, "build", "relwithdebinfo", "server", "rotordem"))
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "figures"))
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        p1 = run(a.rotordem, ["continue", RIG, "--from", "3000", "--to", "8000"], tmp, "p1")
        p2 = run(a.rotordem, ["continue", RIG, "--from", "4000", "--to", "5400", "--period", "2"], tmp, "p2")
        camp = run(a.rotordem, ["modes", RIG, "--rpm", "3000:8000:100", "--orders", "1,0.5"], tmp, "campbell")
        up = run(a.rotordem, ["runup", RIG, "--from", "3000", "--to", "8000", "--rate", "500",
                              "--orders", "1,0.5,2"], tmp, "up")
        down = run(a.rotordem, ["runup", RIG, "--from", "8000", "--to", "3000", "--rate", "-500",
                                "--orders", "1,0.5,2"], tmp, "down")
    plot_continuation(p1, p2, os.path.join(a.out, "continuation.png"))
    plot_campbell(camp, os.path.join(a.out, "campbell.png"))
    plot_bode_polar(up, down, os.path.join(a.out, "runup_bode_polar.png"))
    plot_waterfall(up, os.path.join(a.out, "runup_waterfall.png"))
    for doc, name in ((up, "run-up"), (down, "coast-down")):
        for t in doc["orders"]:
            if t["channel"] == "rotor.x":
                print("%s %gX peak %.3g m at %.1f rpm" % (name, t["order"], t["peak_amplitude_m"], t["peak_speed_rpm"]))
    print("wrote", a.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
