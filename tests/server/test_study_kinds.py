"""The study job kinds (api/study_job.h) over a real loopback socket: `runup`, `continuation`
and `campbell` jobs are validated with problem+json errors at their JSON Pointers, run by the
worker pool, cancelled, and their results served as JSON and as HDF5 files whose datasets are
exactly the "Study files" table of api/HDF5_LAYOUT.md (both ways); "kind": "sweep" is the
sweep job it always was."""

import json
import math
import os
import re
import time
import unittest
import urllib.request

import harness
from harness import SharedServerTest, adiletta_job

try:
    import h5py
except ImportError:  # reported by the tests that need it
    h5py = None
try:
    import jsonschema
except ImportError:
    jsonschema = None

LAYOUT = os.path.join(harness.SOURCE_DIR, "api", "HDF5_LAYOUT.md")
with open(os.path.join(harness.SOURCE_DIR, "api", "openapi.json")) as f:
    OPENAPI = json.load(f)


def validate(instance, schema_name):
    """Against api/openapi.json's components (closed objects: no undocumented field)."""
    if jsonschema is None:
        return
    resolver = jsonschema.RefResolver.from_schema(OPENAPI)
    jsonschema.Draft202012Validator({"$ref": "#/components/schemas/" + schema_name},
                                    resolver=resolver).validate(instance)


def rig_scene():
    with open(os.path.join(harness.EXAMPLES, "adiletta_rig.json")) as f:
        return json.load(f)


def runup_job(**runup):
    params = {"from_rpm": 3000.0, "to_rpm": 4000.0, "rate_rpm_per_s": 2000.0,
              "orders": [1.0, 0.5], "settle_revolutions": 20}
    params.update(runup)
    return {"kind": "runup", "name": "runup", "scene": rig_scene(), "runup": params}


def continuation_job():
    return {"kind": "continuation", "name": "branch", "scene": rig_scene(),
            "continuation": {"from_rpm": 3700.0, "to_rpm": 3900.0, "step_rpm": 50.0,
                             "max_step_rpm": 100.0, "warmup_revolutions": 200,
                             "switch_at_period_doubling": True}}


def campbell_job():
    return {"kind": "campbell", "name": "campbell", "scene": rig_scene(),
            "campbell": {"from_rpm": 3000.0, "to_rpm": 8000.0, "step_rpm": 500.0,
                         "orders": [1.0, 0.5]}}


def study_layout_rows():
    """The "Study files" dataset rows: {kind: {path: (type, units)}}."""
    rows = {}
    with open(LAYOUT) as f:
        for line in f:
            m = re.match(r"^\| `((continuation|campbell|runup)/[^`]+)` \| ([^|]+) \| ([^|]+) \|",
                         line)
            if m:
                rows.setdefault(m.group(2), {})[m.group(1)] = (m.group(3).strip(),
                                                               m.group(4).strip())
    return rows


class StudyKindsTest(SharedServerTest):
    server_args = ("--workers", "1")

    def run_job(self, job):
        validate(job, "StudyJobDocument")
        r = self.s.submit(job)
        self.assertEqual(r.status, 202, r)
        job_id = r.json()["id"]
        done = self.s.wait_finished(job_id)
        self.assertEqual(done["state"], "succeeded", done)
        self.assertIn("hdf5", done["links"])
        result = self.s.get("/v1/jobs/%s/result" % job_id)
        self.assertEqual(result.status, 200, result)
        validate(result.json(), "StudyResult")
        validate(done, "Job")
        return job_id, done, result.json()

    def h5(self, job_id):
        if h5py is None:
            self.skipTest("h5py missing")
        r = self.s.get("/v1/jobs/%s/result.h5" % job_id)
        self.assertEqual(r.status, 200, r)
        path = os.path.join(self.tmp, job_id + ".h5")
        with open(path, "wb") as f:
            f.write(r.body)
        return h5py.File(path, "r")

    def check_layout(self, f, kind):
        documented = study_layout_rows()[kind]
        found = {}

        def visit(name, obj):
            if isinstance(obj, h5py.Dataset) and name.startswith(kind + "/"):
                # continuation/switched_<i>/X: a switched branch, the datasets of continuation/X
                found.setdefault(re.sub(r"^continuation/switched_\d+/", "continuation/", name), obj)

        f.visititems(visit)
        self.assertEqual(sorted(found), sorted(documented))
        for name, d in found.items():
            dtype, units = documented[name]
            actual = "string" if h5py.check_string_dtype(d.dtype) else str(d.dtype)
            self.assertEqual(actual, dtype, name)
            self.assertEqual(d.attrs["units"] if "units" in d.attrs else "—", units, name)
            self.assertTrue(d.attrs.get("long_name"), name)
        self.assertIn("job", f)
        self.assertIn("scene", f)
        self.assertEqual(f.attrs["kind"], kind)

    def test_runup(self):
        job_id, done, doc = self.run_job(runup_job())
        self.assertEqual(doc["kind"], "runup")
        r = doc["runup"]
        self.assertEqual(r["status"], "completed")
        self.assertEqual(r["channels"], ["rotor.x", "rotor.y"])
        speeds = r["windows"]["speed_rpm"]
        self.assertGreater(len(speeds), 10)
        self.assertTrue(3000.0 < speeds[0] < speeds[-1] < 4000.0, speeds[:3])
        tracks = {(t["channel"], t["order"]): t for t in r["order_tracks"]}
        self.assertEqual(len(tracks), 4)
        one = tracks[("rotor.x", 1.0)]["amplitude_m"]
        self.assertEqual(len(one), len(speeds))
        self.assertTrue(all(math.isfinite(a) and a > 0 for a in one))
        self.assertEqual(len(r["waterfall"]["amplitude_m"]), len(speeds))
        with self.h5(job_id) as f:
            self.check_layout(f, "runup")
            self.assertEqual(f["runup/amplitude"].shape, (2, 2, len(speeds)))
            self.assertEqual(list(f["runup/amplitude"][0, 0, :]), one)
            self.assertEqual(f["runup/waterfall"].shape[0], len(speeds))

    def test_coast_down(self):
        _, _, doc = self.run_job(runup_job(from_rpm=4000.0, to_rpm=3000.0,
                                           rate_rpm_per_s=-2000.0))
        speeds = doc["runup"]["windows"]["speed_rpm"]
        self.assertTrue(4000.0 > speeds[0] > speeds[-1] > 3000.0, speeds[:3])

    def test_continuation(self):
        job_id, _, doc = self.run_job(continuation_job())
        c = doc["continuation"]
        self.assertTrue(c["reached_end"], c["stop_reason"])
        self.assertGreater(len(c["branch"]), 3)
        # The rig's synchronous orbit flips at 3825.88 rpm (tests/validation/reference).
        flips = [b for b in c["bifurcations"] if b["type"] == "period_doubling"]
        self.assertEqual(len(flips), 1, c["bifurcations"])
        self.assertAlmostEqual(flips[0]["speed_rpm"], 3825.88, delta=0.02)
        # Switched onto the period-2 branch at the flip: stable above it, up to the range's end.
        self.assertEqual(len(c["switched_branches"]), 1)
        sw = c["switched_branches"][0]
        self.assertEqual(sw["period_revolutions"], 2)
        self.assertTrue(sw["reached_end"], sw["stop_reason"])
        self.assertTrue(all(p["stable"] for p in sw["branch"][2:]))
        self.assertGreater(sw["branch"][-1]["speed_rpm"], 3900.0)
        with self.h5(job_id) as f:
            self.check_layout(f, "continuation")
            self.assertEqual(f["continuation/switched_0/speed_rpm"].shape, (len(sw["branch"]),))
            self.assertEqual(f["continuation/speed_rpm"].shape, (len(c["branch"]),))
            types = [t.decode() if isinstance(t, bytes) else t
                     for t in f["continuation/bifurcations/type"][:]]
            self.assertIn("period_doubling", types)

    def test_campbell(self):
        job_id, _, doc = self.run_job(campbell_job())
        c = doc["campbell"]
        self.assertEqual(len(c["speeds"]), 11)
        # The reference balanced-rotor Hopf of the rig: 6936.88 rpm (tests/validation/reference).
        self.assertAlmostEqual(c["stability_threshold"]["speed_rpm"], 6936.88, delta=0.2)
        with self.h5(job_id) as f:
            self.check_layout(f, "campbell")
            self.assertEqual(f["campbell/frequency_hz"].shape[0], 11)
            self.assertAlmostEqual(f["campbell"].attrs["threshold_rpm"],
                                   c["stability_threshold"]["speed_rpm"])

    def test_bad_inputs_name_the_field(self):
        cases = [
            (runup_job(rate_rpm_per_s=-100.0), "/runup/rate_rpm_per_s"),
            (runup_job(orders=[1.0, 0.3]), "/runup/orders/1"),
            (runup_job(elements=["case"]), "/runup/elements/0"),
            (dict(runup_job(), kind="waterfall"), "/kind"),
            (dict(runup_job(), campbell=campbell_job()["campbell"]), "/campbell"),
            ({"kind": "continuation", "name": "x", "scene": rig_scene()}, "/continuation"),
            ({"kind": "campbell", "name": "x", "scene": rig_scene(),
              "campbell": {"from_rpm": 5000.0, "to_rpm": 4000.0, "step_rpm": 10.0}},
             "/campbell/to_rpm"),
        ]
        job = runup_job()
        del job["runup"]["from_rpm"]
        cases.append((job, "/runup/from_rpm"))
        job = runup_job()
        job["scene"]["elements"][0]["mass"] = -1.0
        cases.append((job, "/scene/elements/0/mass"))
        for doc, pointer in cases:
            r = self.s.submit(doc)
            p = self.assertProblem(r, 422, "invalid-job")
            self.assertIn(pointer, [e["pointer"] for e in p["errors"]], p)

    def test_cancel_a_running_runup(self):
        # About 13e6 RK4 steps (~10 s on one core): cancelled once it runs.
        r = self.s.submit(runup_job(from_rpm=3000.0, to_rpm=8000.0, rate_rpm_per_s=20.0))
        self.assertEqual(r.status, 202, r)
        job_id = r.json()["id"]
        self.s.wait_for(job_id, ("running",))
        started = time.monotonic()
        c = self.s.request("POST", "/v1/jobs/%s/cancel" % job_id)
        self.assertIn(c.status, (200, 202), c)
        done = self.s.wait_finished(job_id, timeout=30)
        self.assertEqual(done["state"], "cancelled", done)
        self.assertLess(time.monotonic() - started, 10.0)

    def test_explicit_sweep_kind(self):
        job = adiletta_job(name="sweep-kind", speeds=(3000.0,), revolutions=20, discard=5)
        job["kind"] = "sweep"
        r = self.s.submit(job)
        self.assertEqual(r.status, 202, r)
        done = self.s.wait_finished(r.json()["id"])
        self.assertEqual(done["state"], "succeeded", done)


if __name__ == "__main__":
    unittest.main()
