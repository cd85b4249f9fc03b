#!/usr/bin/python3
"""Regime intervals of one or more sweep files, as a Markdown table.

  regime_table.py LABEL=SWEEP.h5 [LABEL=SWEEP.h5 ...]

For each file: the runs of consecutive speeds with the same regime ("3000-3820 period-1"),
then the speeds at which the regime changes. Used by run_validation.sh for README.md.
"""
import sys

import h5py


def intervals(path):
    f = h5py.File(path, "r")
    speeds = f["sweep/speed_rpm"][()]
    regimes = [r.decode() if isinstance(r, bytes) else r for r in f["sweep/regime"][()]]
    out = []
    for s, r in zip(speeds, regimes):
        if out and out[-1][2] == r:
            out[-1][1] = s
        else:
            out.append([s, s, r])
    return out


def main():
    for arg in sys.argv[1:]:
        label, path = arg.split("=", 1)
        print(f"\n**{label}** (`{path.split('/')[-1]}`)\n")
        print("| from [rpm] | to [rpm] | regime |")
        print("|---|---|---|")
        for a, b, r in intervals(path):
            print(f"| {a:.0f} | {b:.0f} | {r} |")


if __name__ == "__main__":
    main()
