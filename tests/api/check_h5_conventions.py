#!/usr/bin/env python3
"""Checks result files (written by api_h5_sample: a run file and a sweep file) against
api/HDF5_LAYOUT.md and the conventions generic tools rely on.

usage: check_h5_conventions.py layout LAYOUT.md RUN.h5 SWEEP.h5
       check_h5_conventions.py udunits RUN.h5 SWEEP.h5
       check_h5_conventions.py xarray RUN.h5 SWEEP.h5

layout:  every dataset of the files is a row of the layout document's dataset table, with that
         row's type, units and dimension scale, and every row occurs in one of the files; every
         dataset has a long_name; x/y quantities state their reference frame.
udunits: every `units` attribute (and every unit in an `attribute_units` map) parses with
         libudunits2 (ut_parse), the library CF tools use.
xarray:  xarray.open_dataset(file, group=...) opens each series group, the sweep group and its
         bifurcation subgroup with named dimensions (t, speed_rpm), with the h5netcdf engine and
         with netCDF4 where installed.

Exits 77 (a skip for CTest) when a module or library it needs is missing, saying which.
"""
import ctypes
import ctypes.util
import json
import re
import sys

SKIP = 77

try:
    import h5py
    import numpy as np
except ImportError:
    print("SKIP: the Python module h5py is missing (Debian: apt-get install -y python3-h5py)")
    sys.exit(SKIP)

failures = []


def check(condition, message):
    if not condition:
        failures.append(message)


def as_str(value):
    return value.decode() if isinstance(value, bytes) else str(value)


def datasets(path):
    """{name: h5py.Dataset} of every dataset in the file (names without the leading '/')."""
    found = {}

    def visit(name, obj):
        if isinstance(obj, h5py.Dataset):
            found[name] = obj
    f = h5py.File(path, "r")
    f.visititems(visit)
    return f, found


# ---- layout ----

def layout_rows(markdown):
    """The dataset table of HDF5_LAYOUT.md: [(pattern, path, type, units, dimension)]."""
    rows = []
    for line in markdown.splitlines():
        m = re.match(r"^\| `(/[^`]+)` \| ([^|]+) \| ([^|]+) \| ([^|]+) \|", line)
        if not m:
            continue
        path, dtype, units, dim = (x.strip() for x in m.groups())
        regex = re.escape(path.lstrip("/"))
        regex = regex.replace(re.escape("<k>"), r"\d+")
        for placeholder in ("<element>", "<pair>"):
            regex = regex.replace(re.escape(placeholder), r"[^/]+")
        rows.append((re.compile("^" + regex + "$"), path, dtype, units, dim))
    return rows


def dtype_name(d):
    if h5py.check_string_dtype(d.dtype) is not None:
        return "string (scalar)" if d.shape == () else "string"
    return {np.dtype("float64"): "float64", np.dtype("int8"): "int8",
            np.dtype("int32"): "int32", np.dtype("int64"): "int64"}.get(d.dtype, str(d.dtype))


def dimension_of(d):
    """'scale' for a dimension scale, the scale's name for an attached dataset, '—' otherwise."""
    if as_str(d.attrs.get("CLASS", b"")) == "DIMENSION_SCALE":
        return "scale"
    if d.ndim == 1 and len(d.dims[0]) > 0:
        return d.dims[0][0].name.rsplit("/", 1)[1]
    return "—"


XY = {"x", "y", "vx", "vy", "force_x", "force_y"}


def check_layout(layout_path, paths):
    with open(layout_path) as f:
        rows = layout_rows(f.read())
    check(len(rows) > 40, f"{layout_path}: only {len(rows)} dataset rows found")
    used = set()
    for path in paths:
        f, found = datasets(path)
        with f:
            for name, d in sorted(found.items()):
                matches = [r for r in rows if r[0].match(name)]
                if not matches:
                    check(False, f"{path}: /{name} is not documented in {layout_path}")
                    continue
                _, doc_path, dtype, units, dim = matches[0]
                used.add(doc_path)
                check(dtype_name(d) == dtype, f"/{name}: type {dtype_name(d)}, documented {dtype}")
                actual_units = as_str(d.attrs["units"]) if "units" in d.attrs else "—"
                check(actual_units == units,
                      f"/{name}: units {actual_units!r}, documented {units!r}")
                check(dimension_of(d) == dim,
                      f"/{name}: dimension {dimension_of(d)}, documented {dim}")
                check(as_str(d.attrs.get("long_name", "")) != "", f"/{name}: no long_name")
                if name.rsplit("/", 1)[-1] in XY:
                    check("inertial" in as_str(d.attrs.get("reference_frame", "")),
                          f"/{name}: no reference_frame")
    for _, doc_path, *_ in rows:
        check(doc_path in used, f"{layout_path}: {doc_path} is in no written file")


# ---- udunits ----

UT_UTF8 = 2


def load_udunits():
    name = ctypes.util.find_library("udunits2") or "libudunits2.so.0"
    try:
        lib = ctypes.CDLL(name)
    except OSError:
        return None
    lib.ut_read_xml.restype = ctypes.c_void_p
    lib.ut_read_xml.argtypes = [ctypes.c_char_p]
    lib.ut_parse.restype = ctypes.c_void_p
    lib.ut_parse.argtypes = [ctypes.c_void_p, ctypes.c_char_p, ctypes.c_int]
    lib.ut_free.argtypes = [ctypes.c_void_p]
    lib.ut_set_error_message_handler.restype = ctypes.c_void_p
    lib.ut_set_error_message_handler.argtypes = [ctypes.c_void_p]
    lib.ut_ignore.restype = ctypes.c_int
    lib.ut_set_error_message_handler(ctypes.cast(lib.ut_ignore, ctypes.c_void_p))
    system = lib.ut_read_xml(None)
    if not system:
        return None
    return lambda unit: _parses(lib, system, unit)


def _parses(lib, system, unit):
    u = lib.ut_parse(system, unit.encode(), UT_UTF8)
    if not u:
        return False
    lib.ut_free(u)
    return True


def check_udunits(paths):
    parses = load_udunits()
    if parses is None:
        print("SKIP: libudunits2 is missing (Debian: apt-get install -y libudunits2-0)")
        sys.exit(SKIP)
    # The checker itself must be able to fail.
    check(not parses("-") and not parses("SI per DOF"), "ut_parse accepts '-': broken checker")
    seen = set()

    def visit_object(path, name, obj):
        if "units" in obj.attrs:
            unit = as_str(obj.attrs["units"])
            seen.add(unit)
            check(parses(unit), f"{path}: /{name}: units {unit!r} is not UDUNITS-2")
        if "attribute_units" in obj.attrs:
            for key, unit in json.loads(as_str(obj.attrs["attribute_units"])).items():
                seen.add(unit)
                check(parses(unit), f"{path}: /{name}@{key}: unit {unit!r} is not UDUNITS-2")

    for path in paths:
        with h5py.File(path, "r") as f:
            f.visititems(lambda name, obj, path=path: visit_object(path, name, obj))
    print("units seen:", ", ".join(sorted(seen)))


# ---- xarray ----

def check_xarray(run_path, sweep_path):
    try:
        import xarray as xr
    except ImportError:
        print("SKIP: the Python module xarray is missing (Debian: apt-get install -y "
              "python3-xarray python3-h5netcdf)")
        sys.exit(SKIP)
    engines = []
    for engine, module in (("h5netcdf", "h5netcdf"), ("netcdf4", "netCDF4")):
        try:
            __import__(module)
            engines.append(engine)
        except ImportError:
            print(f"note: {module} is missing, engine {engine} not checked")
    if not engines:
        print("SKIP: neither h5netcdf nor netCDF4 is installed (Debian: python3-h5netcdf)")
        sys.exit(SKIP)
    for engine in engines:
        with xr.open_dataset(run_path, group="runs/0/orbit/rotor", engine=engine) as ds:
            check(dict(ds.sizes) == {"t": 5000}, f"{engine} orbit dims {dict(ds.sizes)}")
            check(set(ds.data_vars) == {"x", "y", "vx", "vy", "spin_angle", "spin_rate"},
                  f"{engine} orbit variables {sorted(ds.data_vars)}")
            check(ds["x"].dims == ("t",) and ds["x"].attrs.get("units") == "m",
                  f"{engine} orbit x {ds['x'].dims} {ds['x'].attrs}")
            check("t" in ds.coords and ds["t"].attrs.get("units") == "s",
                  f"{engine} orbit coordinate t")
            check(float(ds["x"][0]) == 1.0e-4, f"{engine} orbit x[0] = {float(ds['x'][0])}")
        for group, dim in (("runs/0/poincare/rotor", "t"), ("runs/0/contacts/rotor:case", "t"),
                           ("runs/0/bearings/journal_left:housing_left", "t"),
                           ("runs/0/extremes", "element")):
            with xr.open_dataset(run_path, group=group, engine=engine) as ds:
                check(list(ds.sizes) == [dim], f"{engine} {group} dims {dict(ds.sizes)}")
        with xr.open_dataset(run_path, group="runs/0/final_state", engine=engine) as ds:
            check(ds["q"].dims == ("dof",) and ds["contact_in_contact"].dims == ("contact_pair",),
                  f"{engine} final_state dims {dict(ds.sizes)}")
        with xr.open_dataset(sweep_path, group="sweep", engine=engine) as ds:
            check(dict(ds.sizes) == {"speed_rpm": 3}, f"{engine} sweep dims {dict(ds.sizes)}")
            check(list(ds["speed_rpm"].values) == [3000.0, 3500.0, 4000.0],
                  f"{engine} sweep speed_rpm {ds['speed_rpm'].values}")
            check(list(ds["period"].values) == [1, 2, 3], f"{engine} sweep period")
            check(ds["regime"].dims == ("speed_rpm",), f"{engine} sweep regime dims")
        with xr.open_dataset(sweep_path, group="sweep/bifurcation", engine=engine) as ds:
            check(dict(ds.sizes) == {"speed_rpm": 3 * 64},
                  f"{engine} bifurcation dims {dict(ds.sizes)}")
            check(ds["x"].dims == ("speed_rpm",), f"{engine} bifurcation x dims")
    print("engines:", ", ".join(engines))


def main(argv):
    if len(argv) < 2 or argv[1] not in ("layout", "udunits", "xarray"):
        print(__doc__)
        return 2
    mode = argv[1]
    if mode == "layout":
        if len(argv) != 5:
            print(__doc__)
            return 2
        check_layout(argv[2], argv[3:])
    elif mode == "udunits":
        check_udunits(argv[2:])
    else:
        if len(argv) != 4:
            print(__doc__)
            return 2
        check_xarray(argv[2], argv[3])
    for failure in failures:
        print("FAIL:", failure)
    print(f"{mode}: {len(failures)} failure(s)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
