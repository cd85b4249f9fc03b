"""Every series of the registry (core/run/series.h) over a real socket: a job that asks for
every output (orbit, Poincare, contact forces, bearing forces) serves each of them by its link,
the bearing series with the film forces and the eccentricity in their units, and every series
group of the HDF5 file is sliceable over HTTP with exactly the file's samples (h5py)."""

import math
import unittest
import urllib.parse

import harness
from harness import ServerTest, adiletta_job

try:
    import h5py
except ImportError:  # reported by the test that needs it
    h5py = None

# Units as the HDF5 file stores them (UDUNITS-2: "1" for the dimensionless e/C).
BEARING_UNITS = {"t": "s", "force_x": "N", "force_y": "N", "eccentricity": "1"}


def every_output_job():
    job = adiletta_job(name="series", speeds=(3000.0,), revolutions=20, discard=5)
    job["numerics"]["outputs"]["bearing_forces"] = True
    return job


class SeriesTest(ServerTest):
    def setUp(self):
        super().setUp()
        self.s = self.server("--workers", "1")
        r = self.s.submit(every_output_job())
        self.assertEqual(r.status, 202, r)
        self.id = r.json()["id"]
        done = self.s.wait_finished(self.id)
        self.assertEqual(done["state"], "succeeded", done)
        self.links = self.s.get("/v1/jobs/%s/result" % self.id).json()["speeds"][0]["links"]

    def get(self, path):
        r = self.s.get(path)
        self.assertEqual(r.status, 200, r)
        return r.json()

    def test_bearings(self):
        self.assertEqual(self.links["bearings"], "/v1/jobs/%s/speeds/0/bearings" % self.id)
        doc = self.get(self.links["bearings"] + "?count=50&stride=2")
        self.assertEqual(doc["kind"], "bearings")
        self.assertEqual(len(doc["series"]), 2)  # the rig's two journal bearings
        for name, s in doc["series"].items():
            self.assertIn(":", name)
            self.assertGreater(s["total"], 100)
            self.assertEqual(s["count"], 50)
            cols = s["columns"]
            self.assertEqual({c: v["unit"] for c, v in cols.items()}, BEARING_UNITS)
            ecc = cols["eccentricity"]["values"]
            self.assertTrue(all(0.0 <= e < 1.0 for e in ecc), ecc)
            # The film carries the rotor: a non-zero force, finite everywhere.
            fx, fy = cols["force_x"]["values"], cols["force_y"]["values"]
            self.assertTrue(all(math.isfinite(v) for v in fx + fy))
            self.assertGreater(max(math.hypot(a, b) for a, b in zip(fx, fy)), 0.0)
            t = cols["t"]["values"]
            self.assertTrue(all(b > a for a, b in zip(t, t[1:])))
        name = sorted(doc["series"])[0]
        one = self.get(self.links["bearings"] + "?count=3&name=" + urllib.parse.quote(name))
        self.assertEqual(list(one["series"]), [name])
        self.assertProblem(self.s.get(self.links["bearings"] + "?element=nope"), 404,
                           "not-found")

    def test_without_bearing_outputs(self):
        r = self.s.submit(adiletta_job(name="plain", speeds=(3000.0,), revolutions=5, discard=1))
        job_id = r.json()["id"]
        self.assertEqual(self.s.wait_finished(job_id)["state"], "succeeded")
        doc = self.get("/v1/jobs/%s/speeds/0/bearings" % job_id)
        self.assertEqual(doc["series"], {})

    def test_unknown_series_lists_the_registry(self):
        p = self.assertProblem(self.s.get("/v1/jobs/%s/speeds/0/velocity" % self.id), 404,
                               "not-found")
        for segment in ("orbit", "poincare", "contact-forces", "bearings"):
            self.assertIn(segment, p["detail"])

    @unittest.skipIf(h5py is None, "python3-h5py is not installed")
    def test_every_hdf5_series_is_sliceable(self):
        path = self.tmp + "/result.h5"
        r = self.s.get("/v1/jobs/%s/result.h5" % self.id)
        self.assertEqual(r.status, 200)
        with open(path, "wb") as f:
            f.write(r.body)
        slices = {kind: self.get(link + "?start=3&count=7&stride=2")
                  for kind, link in self.links.items()}
        matched = set()
        with h5py.File(path, "r") as f:
            run = f["runs/0"]
            for group_name, group in run.items():
                if not isinstance(group, h5py.Group):
                    continue
                series = {name: g for name, g in group.items()
                          if isinstance(g, h5py.Group) and "t" in g}
                if not series:
                    continue
                # The slice whose series are exactly this group's.
                found = [k for k, doc in slices.items() if set(doc["series"]) == set(series)]
                self.assertEqual(len(found), 1, (group_name, sorted(series)))
                doc = slices[found[0]]
                for name, g in series.items():
                    cols = doc["series"][name]["columns"]
                    datasets = {c for c, d in g.items() if isinstance(d, h5py.Dataset)}
                    self.assertEqual(set(cols), datasets, (group_name, name))
                    for c in datasets:
                        self.assertEqual(cols[c]["unit"], g[c].attrs["units"])
                        self.assertEqual(cols[c]["values"], [v.item() for v in g[c][3:17:2]])
                matched.add(group_name)
        self.assertEqual(matched, {"orbit", "poincare", "contacts", "bearings"})


if __name__ == "__main__":
    unittest.main(verbosity=2)
