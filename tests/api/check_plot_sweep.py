#!/usr/bin/env python3
"""clients/plot_sweep.py on a sweep file (api_h5_sample's synthetic sweep) and on the same sweep
as JSON: every option its --help names is accepted, the PNGs are written, a speed off the grid
is reported with the one used, and wrong inputs (a job document, a one-run file, an unknown
element, a bad --clearance) end with a message naming the problem and a non-zero exit.

usage: check_plot_sweep.py PLOT_SWEEP.py SWEEP.h5

Exits 77 (a skip for CTest) when h5py or matplotlib is missing.
"""
import json
import os
import re
import subprocess
import sys
import tempfile

try:
    import h5py
    import matplotlib  # noqa: F401
except ImportError as e:
    print(f"SKIP: the Python module {e.name} is missing (Debian: python3-h5py, "
          f"python3-matplotlib)")
    sys.exit(77)

failures = []


def check(condition, message):
    if not condition:
        failures.append(message)


def main(script, sweep):
    tmp = tempfile.mkdtemp(prefix="plot-sweep-test-")

    def run(*args):
        return subprocess.run([sys.executable, script, *args], capture_output=True, text=True,
                              timeout=120)

    helptext = run("--help").stdout
    synopsis, _, listed = helptext.partition("\noptions:")
    options = set(re.findall(r"^\s+(?:-\w, )?--([a-z][a-z-]*)", listed, re.M)) - {"help"}
    check(options == {"out-dir", "speeds", "plane", "element", "clearance"},
          f"--help lists {sorted(options)}")
    usage_line = next((line for line in synopsis.splitlines() if "plot_sweep.py SWEEP" in line),
                      "")
    usage_line += next((line for line in synopsis.splitlines() if "[--plane" in line), "")
    named = set(re.findall(r"--([a-z][a-z-]*)", usage_line))
    check(named and named <= options, f"the synopsis names {sorted(named - options)} too")
    out = os.path.join(tmp, "h5")
    r = run(sweep, "--out-dir", out, "--speeds", "3000,3600", "--plane", "x_y",
            "--element", "rotor", "--clearance", "2e-4")
    check(r.returncode == 0, f"HDF5 input failed: {r.stderr}")
    check("3600 rpm is not on the sweep's grid, using 3500 rpm" in r.stderr, r.stderr)
    for name in ("bifurcation.png", "poincare_3000.png", "poincare_3500.png", "sections.png"):
        check(os.path.getsize(os.path.join(out, name)) > 10000, f"{name} missing or empty")

    # The same sweep as the JSON summary (the per-speed JSON the file stores).
    with h5py.File(sweep, "r") as f:
        speeds = [json.loads(a) for a in f["sweep/analysis_json"][()]]
    summary = os.path.join(tmp, "sweep.json")
    with open(summary, "w") as f:
        json.dump({"name": "synthetic", "plane": "x_y", "speeds": speeds}, f)
    out = os.path.join(tmp, "json")
    r = run(summary, "--out-dir", out, "--speeds", "4000", "--plane", "x_vx")
    check(r.returncode == 0, f"JSON input failed: {r.stderr}")
    check(os.path.exists(os.path.join(out, "poincare_4000.png")), "JSON: no section PNG")

    job = os.path.join(os.path.dirname(script), "..", "api", "examples", "adiletta_sweep.json")
    cases = [((job,), "job or scene document"),
             ((sweep, "--element", "nope"), 'no Poincare section of "nope"'),
             ((sweep, "--clearance", "-1"), "--clearance"),
             ((sweep, "--speeds", "3000,fast"), "--speeds")]
    with h5py.File(os.path.join(tmp, "run.h5"), "w") as f:
        f.create_group("runs/0")
    cases.append(((os.path.join(tmp, "run.h5"),), "no /sweep group"))
    for args, message in cases:
        r = run(*args, "--out-dir", os.path.join(tmp, "bad"))
        check(r.returncode != 0 and message in r.stderr and "Traceback" not in r.stderr,
              f"{args}: exit {r.returncode}, stderr {r.stderr!r}")

    for failure in failures:
        print("FAIL:", failure)
    print(f"plot_sweep: {len(failures)} failure(s)")
    return 1 if failures else 0


if __name__ == "__main__":
    if len(sys.argv) != 3:
        print(__doc__)
        sys.exit(2)
    sys.exit(main(sys.argv[1], sys.argv[2]))
