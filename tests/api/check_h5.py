#!/usr/bin/env python3
"""Reads a file written by the HDF5 result writer (api_h5_sample) with h5py and checks the
layout of api/HDF5_LAYOUT.md: names, shapes, dtypes and units.

usage: check_h5.py FILE.h5

Exits 77 (a skip for CTest) when the h5py module is missing.
"""
import json
import sys

try:
    import h5py
    import numpy as np
except ImportError:
    print("SKIP: the Python module h5py is missing (Debian: apt-get install -y python3-h5py)")
    sys.exit(77)

SERIES_SAMPLES = 5000   # tests/api/synthetic_result.h: kSeriesSamples
POINCARE_SAMPLES = 64   # kPoincareSamples
ORBIT_AMPLITUDE = 1.0e-4  # kOrbitAmplitude [m]: x(t = 0)
UNITS = {"t": "s", "x": "m", "y": "m", "vx": "m/s", "vy": "m/s", "spin_angle": "rad",
         "spin_rate": "rad/s",
         "normal_force": "N", "tangential_force": "N", "penetration": "m", "phase": "1",
         "force_x": "N", "force_y": "N", "eccentricity": "1"}
COLUMNS = {"orbit": ["t", "x", "y", "vx", "vy", "spin_angle", "spin_rate"],
           "poincare": ["t", "x", "y", "vx", "vy"],
           "contacts": ["t", "normal_force", "tangential_force", "penetration", "phase"],
           "bearings": ["t", "force_x", "force_y", "eccentricity"]}
RUB_ATTRIBUTES = ["impacts", "impacts_per_revolution", "contact_time_fraction",
                  "sliding_fraction", "peak_normal_force", "mean_impulse_per_impact",
                  "peak_penetration"]

failures = []


def check(condition, message):
    if not condition:
        failures.append(message)


def as_str(value):
    return value.decode() if isinstance(value, bytes) else str(value)


def main(path):
    with h5py.File(path, "r") as f:
        check(as_str(f.attrs["format"]) == "rotordem-results", "file attribute format")
        check(int(f.attrs["format_version"]) == 2, "file attribute format_version")
        for name in ("rotordem_version", "created"):
            check(as_str(f.attrs[name]) != "", f"file attribute {name}")
        scene = json.loads(as_str(f["scene"][()]))
        check(scene["name"] == "synthetic" and len(scene["elements"]) == 2, "/scene content")

        def visit(name, obj):
            # Numeric datasets carry units, text has none; q/v/v_half mix m and rad (comment).
            if isinstance(obj, h5py.Dataset):
                check("long_name" in obj.attrs, f"/{name} has no long_name attribute")
                if obj.dtype.kind in "fiu" and "comment" not in obj.attrs:
                    check("units" in obj.attrs, f"/{name} has no units attribute")
        f.visititems(visit)

        run = f["runs/0"]
        check(float(run.attrs["speed_rpm"]) == 3000.0, "speed_rpm attribute")
        check(as_str(run.attrs["status"]) == "completed", "status attribute")
        check(json.loads(as_str(run.attrs["attribute_units"]))["dt"] == "s", "attribute_units")
        expected_groups = {"orbit": ["rotor"], "poincare": ["rotor"],
                           "contacts": ["journal_left:housing_left", "rotor:case"],
                           "bearings": ["journal_left:housing_left"]}
        for kind, names in expected_groups.items():
            check(sorted(run[kind].keys()) == names, f"{kind} groups: {list(run[kind].keys())}")
        for kind, columns in COLUMNS.items():
            for group_name, group in run[kind].items():
                if kind == "contacts" and group_name != "rotor:case":
                    check(len(group) == 0, f"{kind}/{group_name} should hold attributes only")
                    continue
                samples = POINCARE_SAMPLES if kind == "poincare" else SERIES_SAMPLES
                for column in columns:
                    d = group[column]
                    check(d.shape == (samples,), f"{kind}/{group_name}/{column} shape {d.shape}")
                    check(as_str(d.attrs["units"]) == UNITS[column],
                          f"{kind}/{group_name}/{column} units {as_str(d.attrs['units'])}")
        phase = run["contacts/rotor:case/phase"]
        check(phase.dtype == np.int8, f"phase dtype {phase.dtype}")
        check(set(np.unique(phase[()])) <= {0, 1, 2}, "phase codes")
        check([as_str(c) for c in phase.attrs["codes"]] == ["separated", "stick", "slip"],
              "phase codes attribute")
        for name in RUB_ATTRIBUTES:
            check(name in run["contacts/rotor:case"].attrs, f"rub attribute {name}")
        check(int(run["contacts/rotor:case"].attrs["impacts"]) == 12, "impacts")
        x = run["orbit/rotor/x"][()]
        check(x[0] == ORBIT_AMPLITUDE, f"orbit x[0] = {x[0]}")  # float64 round-trips exactly
        elements = [as_str(e) for e in run["extremes/element"][()]]
        check(elements == ["rotor", "journal_left"], f"extremes/element {elements}")
        check(run["extremes/max_radius"].shape == (2,), "extremes/max_radius shape")
        check(len(run["warnings"]) == 2, "warnings")
        check(run["final_state/q"].shape == (4,), "final_state/q shape")

    for failure in failures:
        print("FAIL:", failure)
    print(f"{path}: {len(failures)} failure(s)")
    return 1 if failures else 0


if __name__ == "__main__":
    if len(sys.argv) != 2:
        print(__doc__)
        sys.exit(2)
    sys.exit(main(sys.argv[1]))
