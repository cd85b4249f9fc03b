#!/usr/bin/env python3
"""Compare two rotordem output files (HDF5 or JSON) bit for bit, ignoring run-time metadata.

usage: compare.py A B      exit 0 when every dataset/array/number is identical, else prints the differences.
Ignored: attributes/keys whose name contains wall, elapsed, seconds_spent, created, version, timestamp, host, build.
New datasets/keys present only in B are reported as 'added' but do not fail (layouts may grow);
anything missing from B or different fails.
"""
import json, sys
import numpy as np

SKIP = ("wall", "elapsed", "created", "version", "timestamp", "host", "build", "cpu_seconds", "duration")

def skip(name):
    n = name.lower()
    return any(s in n for s in SKIP)

fails, adds = [], []

def cmp_val(path, a, b):
    if isinstance(a, dict) and isinstance(b, dict):
        for k in a:
            if skip(k):
                continue
            if k not in b:
                fails.append(f"missing in B: {path}/{k}")
            else:
                cmp_val(f"{path}/{k}", a[k], b[k])
        for k in b:
            if k not in a and not skip(k):
                adds.append(f"{path}/{k}")
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            fails.append(f"length {path}: {len(a)} vs {len(b)}")
        else:
            for i, (x, y) in enumerate(zip(a, b)):
                cmp_val(f"{path}[{i}]", x, y)
    else:
        if a != b and not (isinstance(a, float) and isinstance(b, float) and np.isnan(a) and np.isnan(b)):
            fails.append(f"value {path}: {a!r} vs {b!r}")

def h5(a, b):
    import h5py
    fa, fb = h5py.File(a, "r"), h5py.File(b, "r")
    # Object references (dimension scales' DIMENSION_LIST / REFERENCE_LIST) compare by the path
    # they point to: two files' references are distinct objects even when identical. Paths come
    # from one walk of each file (h5py's .name of a dereferenced object searches the file).
    def path_index(f):
        index = {}
        f.visititems(lambda n, o: index.setdefault(h5py.h5o.get_info(o.id).addr, "/" + n))
        return index
    index = {id(fa): path_index(fa), id(fb): path_index(fb)}
    def names(v, f):
        if isinstance(v, h5py.Reference):
            return index[id(f)].get(h5py.h5o.get_info(f[v].id).addr) if v else None
        if isinstance(v, np.ndarray) and (v.dtype.kind == 'O' or v.dtype.names):
            if v.dtype.names:
                return [tuple(names(x[n], f) for n in v.dtype.names) for x in v.ravel()]
            return [names(x, f) for x in v.ravel()]
        if isinstance(v, np.void) and v.dtype.names:
            return tuple(names(v[n], f) for n in v.dtype.names)
        return v.tolist() if isinstance(v, np.generic) else v
    def attrs(path, oa, ob):
        for k in oa.attrs:
            if skip(k):
                continue
            if k not in ob.attrs:
                fails.append(f"missing attr in B: {path}@{k}")
                continue
            va, vb = oa.attrs[k], ob.attrs[k]
            if isinstance(va, np.ndarray) and (va.dtype.kind == 'O' or va.dtype.names):
                if names(va, fa) != names(vb, fb):
                    fails.append(f"attr {path}@{k}: {names(va, fa)!r} vs {names(vb, fb)!r}")
            elif not np.array_equal(np.asarray(va), np.asarray(vb)):
                fails.append(f"attr {path}@{k}: {va!r} vs {vb!r}")
    def walk(path, ga, gb):
        attrs(path, ga, gb)
        for k in ga:
            p = f"{path}/{k}"
            if skip(k):
                continue
            if k not in gb:
                fails.append(f"missing in B: {p}")
                continue
            oa, ob = ga[k], gb[k]
            if isinstance(oa, h5py.Group):
                walk(p, oa, ob)
            else:
                attrs(p, oa, ob)
                da, db = oa[()], ob[()]
                if isinstance(da, bytes) or isinstance(db, bytes):
                    if da != db and not p.endswith("/job") and "scene" not in p:
                        fails.append(f"bytes {p} differ")
                    elif da != db:
                        # JSON text: compare parsed
                        try:
                            cmp_val(p, json.loads(da), json.loads(db))
                        except Exception:
                            fails.append(f"text {p} differs")
                    continue
                da, db = np.asarray(da), np.asarray(db)
                if da.dtype.kind == 'O' and db.dtype.kind == 'O':
                    if da.shape != db.shape:
                        fails.append(f"shape {p}: {da.shape} vs {db.shape}")
                        continue
                    for i, (x, y) in enumerate(zip(da.ravel(), db.ravel())):
                        if x == y:
                            continue
                        try:
                            cmp_val(f"{p}[{i}]", json.loads(x), json.loads(y))
                        except Exception:
                            fails.append(f"text {p}[{i}] differs")
                    continue
                if da.dtype.names and db.dtype.names:
                    for name in da.dtype.names:
                        if skip(name):
                            continue
                        if name not in db.dtype.names:
                            fails.append(f"missing column in B: {p}.{name}")
                        elif not np.array_equal(da[name], db[name], equal_nan=da[name].dtype.kind == 'f'):
                            fails.append(f"column {p}.{name} differs")
                    continue
                if da.shape != db.shape:
                    fails.append(f"shape {p}: {da.shape} vs {db.shape}")
                elif da.dtype.kind == 'f':
                    if not np.array_equal(da, db, equal_nan=True):
                        n = int(np.sum(~((da == db) | (np.isnan(da) & np.isnan(db)))))
                        fails.append(f"data {p}: {n} values differ (max |diff| {np.nanmax(np.abs(da - db)):.3g})")
                elif not np.array_equal(da, db):
                    fails.append(f"data {p} differs")
        for k in gb:
            if k not in ga and not skip(k):
                adds.append(f"{path}/{k}")
    walk("", fa, fb)

a, b = sys.argv[1], sys.argv[2]
if a.endswith(".h5"):
    h5(a, b)
else:
    cmp_val("", json.load(open(a)), json.load(open(b)))
for x in adds[:20]:
    print("added (ok):", x)
for x in fails[:50]:
    print("DIFF:", x)
print(f"{a}: {'IDENTICAL' if not fails else f'{len(fails)} differences'}")
sys.exit(1 if fails else 0)
