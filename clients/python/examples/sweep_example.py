#!/usr/bin/python3
"""Submit a sweep to a rotordem server, watch it, and read its results with the Python client.

  sweep_example.py [--url http://127.0.0.1:8080] [--token T] [--job JOB.json] [--out DIR]

Default job: api/examples/jeffcott_rub_sweep.json (4 speeds, about a second), which keeps the
rotor's orbit and its rub forces. Prints the regime of each speed and the largest orbit radius
in units of the clearance, downloads the HDF5 file (resumable) into DIR and, where xarray is
installed, opens one orbit of it with named dimensions.
"""
import argparse
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))  # run from the clone without installing

import numpy as np  # noqa: E402

from rotordem import ApiError, Client, JobFailed  # noqa: E402

SOURCE = os.path.dirname(os.path.dirname(os.path.dirname(HERE)))


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--url", default=os.environ.get("ROTORDEM_URL", "http://127.0.0.1:8080"))
    ap.add_argument("--token", default=os.environ.get("ROTORDEM_TOKEN"))
    ap.add_argument("--job", default=os.path.join(SOURCE, "api", "examples",
                                                  "jeffcott_rub_sweep.json"))
    ap.add_argument("--out", default="results")
    args = ap.parse_args()

    client = Client(args.url, token=args.token)
    try:
        job = client.submit(args.job)
        print(f"job {job.id} queued")
        job.wait(progress=lambda p: print(f"  {p.state}: {p.speeds_done}/{p.speeds_total} "
                                          f"speeds", flush=True))
    except ApiError as e:  # e.g. 422 with every JSON Pointer, 401 without a valid token
        sys.exit(f"rejected: {e}")
    except JobFailed as e:
        sys.exit(str(e))

    result = job.result()
    for k, speed in enumerate(result["speeds"]):
        line = f"{speed['rpm']:8.1f} rpm  {speed['regime'] or 'unclassified':15s}"
        try:
            orbit = job.series(k, "orbit", element=speed["observed_element"])
            radius = np.hypot(orbit["x"], orbit["y"]).max() / speed["length_scale_m"]
            line += f"  max |r|/C = {radius:.3f}  ({len(orbit)} samples, x in {orbit.unit('x')})"
        except ApiError as e:
            if e.status != 404:  # 404: the job did not keep this orbit
                raise
        print(line)

    os.makedirs(args.out, exist_ok=True)
    path = job.download(os.path.join(args.out, f"{job.id}.h5"))
    print(f"HDF5: {path}")
    try:
        import xarray as xr
        element = result["speeds"][0]["observed_element"]
        ds = xr.open_dataset(path, group=f"runs/0/orbit/{element}", engine="h5netcdf")
        print(f"xarray: runs/0/orbit/{element}: dims {dict(ds.sizes)}, "
              f"variables {sorted(ds.data_vars)}")
        ds.close()
    except (ImportError, ValueError, OSError) as e:
        print(f"(xarray not used: {e})")


if __name__ == "__main__":
    main()
