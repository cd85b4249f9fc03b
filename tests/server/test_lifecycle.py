"""The whole life of a job over a real socket: submit, poll with ETag (304), the JSON result,
series slices (start/count/stride, the cap), the HDF5 download read back with h5py and fetched
by byte ranges with curl, the job list, and delete."""

import os
import subprocess
import unittest

import harness
from harness import ServerTest, adiletta_job

try:
    import h5py
except ImportError:  # reported by the test that needs it
    h5py = None

MAX_POINTS = 1000  # the server's cap for this test (small, so that capping is exercised)


def curl(*args, timeout=30):
    return subprocess.run(["curl", "-sS", *args], capture_output=True, timeout=timeout,
                          check=True)


class LifecycleTest(ServerTest):
    def setUp(self):
        super().setUp()
        self.s = self.server("--workers", "1", "--max-points", str(MAX_POINTS))
        r = self.s.submit(adiletta_job())
        self.assertEqual(r.status, 202, r)
        self.id = r.json()["id"]
        self.assertEqual(r.headers["location"], "/v1/jobs/" + self.id)
        self.submitted = r.json()
        self.done = self.s.wait_finished(self.id)

    def test_submitted_resource(self):
        j = self.submitted
        self.assertIn(j["state"], ("queued", "running"))
        self.assertEqual(j["name"], "small")
        self.assertEqual(j["progress"]["speeds_total"], 2)
        for key in ("speeds", "revolutions", "steps", "output_points", "estimated_seconds"):
            self.assertGreater(j["cost"][key], 0, key)
        self.assertEqual(j["cost"]["speeds"], 2)
        self.assertIsNotNone(j["timings"]["submitted"])
        self.assertIsNone(j["timings"]["finished"])
        self.assertIsNone(j["error"])

    def test_finished_resource_and_etag(self):
        j = self.done
        self.assertEqual(j["state"], "succeeded", j)
        self.assertEqual(j["progress"]["speeds_done"], 2)
        self.assertEqual(j["progress"]["fraction"], 1.0)
        self.assertEqual(j["progress"]["last_speed_rpm"], 3500.0)
        self.assertEqual(j["progress"]["estimated_seconds_left"], 0.0)
        t = j["timings"]
        self.assertTrue(t["submitted"] <= t["started"] <= t["finished"], t)
        self.assertGreater(t["run_seconds"], 0.0)
        self.assertEqual(j["attempts"], 1)
        self.assertGreater(j["steps"], 0)
        self.assertGreater(j["result_bytes"], 0)
        self.assertEqual(j["links"]["result"], "/v1/jobs/%s/result" % self.id)

        r = self.s.get("/v1/jobs/" + self.id)
        etag = r.headers["etag"]
        self.assertTrue(etag.startswith('"') and etag.endswith('"'), etag)
        again = self.s.get("/v1/jobs/" + self.id, headers={"If-None-Match": etag})
        self.assertEqual(again.status, 304, again)
        self.assertEqual(again.body, b"")
        self.assertEqual(again.headers["etag"], etag)
        weak = self.s.get("/v1/jobs/" + self.id, headers={"If-None-Match": '"x", W/' + etag})
        self.assertEqual(weak.status, 304)
        other = self.s.get("/v1/jobs/" + self.id, headers={"If-None-Match": '"other"'})
        self.assertEqual(other.status, 200)
        self.assertEqual(other.json(), j)

    def test_etag_changes_with_the_job(self):
        r = self.s.submit(harness.slow_job(speeds=3, revolutions=150))
        job_id = r.json()["id"]
        seen = {}
        while True:
            g = self.s.get("/v1/jobs/" + job_id)
            body = g.body
            etag = g.headers["etag"]
            if etag in seen:
                self.assertEqual(seen[etag], body, "one ETag, two representations")
            seen[etag] = body
            if g.json()["state"] in ("succeeded", "failed"):
                break
        states = {harness.json.loads(b)["state"] for b in seen.values()}
        self.assertIn("succeeded", states)
        self.assertGreaterEqual(len(seen), 2, "the ETag never changed")

    def test_result_summary(self):
        r = self.s.get("/v1/jobs/%s/result" % self.id)
        self.assertEqual(r.status, 200, r)
        self.assertEqual(r.headers["content-type"], "application/json")
        doc = r.json()
        self.assertEqual(doc["job"], self.id)
        self.assertEqual(doc["links"]["hdf5"], "/v1/jobs/%s/result.h5" % self.id)
        self.assertEqual([s["rpm"] for s in doc["speeds"]], [3000.0, 3500.0])
        for k, speed in enumerate(doc["speeds"]):
            self.assertEqual(speed["index"], k)
            self.assertIn("regime", speed)
            self.assertIn("run", speed)
            self.assertEqual(speed["links"]["orbit"],
                             "/v1/jobs/%s/speeds/%d/orbit" % (self.id, k))
        etag = r.headers["etag"]
        self.assertEqual(self.s.get("/v1/jobs/%s/result" % self.id,
                                    headers={"If-None-Match": etag}).status, 304)

    def slice(self, k, kind, query=""):
        return self.s.get("/v1/jobs/%s/speeds/%d/%s%s" % (self.id, k, kind, query))

    def test_slices(self):
        r = self.slice(0, "orbit", "?element=journal_left&start=5&count=7&stride=3")
        self.assertEqual(r.status, 200, r)
        doc = r.json()
        self.assertEqual((doc["start"], doc["count"], doc["stride"]), (5, 7, 3))
        self.assertEqual(doc["speed_rpm"], 3000.0)
        self.assertFalse(doc["capped"])
        series = doc["series"]["journal_left"]
        self.assertEqual(series["count"], 7)
        self.assertEqual(series["next_start"], 5 + 7 * 3)
        units = {name: c["unit"] for name, c in series["columns"].items()}
        self.assertEqual(units, {"t": "s", "x": "m", "y": "m", "vx": "m/s", "vy": "m/s",
                                 "spin_angle": "rad", "spin_rate": "rad/s"})
        for c in series["columns"].values():
            self.assertEqual(len(c["values"]), 7)
        t = series["columns"]["t"]["values"]
        steps = [b - a for a, b in zip(t, t[1:])]
        self.assertAlmostEqual(min(steps), max(steps), delta=1e-12 + 1e-6 * max(steps))
        self.assertIn("start=26", doc["links"]["next"])

        # The end of the series: fewer samples, no next.
        total = series["total"]
        end = self.slice(0, "orbit", "?start=%d&count=10" % (total - 4)).json()
        self.assertEqual(end["series"]["journal_left"]["count"], 4)
        self.assertIsNone(end["series"]["journal_left"]["next_start"])
        self.assertEqual(end["links"], {})
        past = self.slice(0, "orbit", "?start=%d" % (total + 10)).json()
        self.assertEqual(past["series"]["journal_left"]["count"], 0)

    def test_slice_cap(self):
        doc = self.slice(1, "orbit", "?count=%d" % (MAX_POINTS * 5)).json()
        self.assertTrue(doc["capped"])
        self.assertEqual(doc["count"], MAX_POINTS)
        self.assertEqual(len(doc["series"]["journal_left"]["columns"]["x"]["values"]), MAX_POINTS)
        self.assertEqual(doc["series"]["journal_left"]["next_start"], MAX_POINTS)
        # No count: as much as the cap allows; two series share it.
        both = self.slice(1, "poincare").json()
        self.assertEqual(sorted(both["series"]), ["journal_left", "rotor"])
        for s in both["series"].values():
            self.assertEqual(s["total"], 50)  # one sample per recorded revolution
            self.assertEqual(s["count"], 50)
        self.assertLessEqual(sum(s["count"] for s in both["series"].values()), MAX_POINTS)

    def test_contact_forces(self):
        doc = self.slice(0, "contact-forces", "?count=3").json()
        self.assertGreaterEqual(len(doc["series"]), 1)
        for name, s in doc["series"].items():
            self.assertIn(":", name)
            cols = s["columns"]
            self.assertEqual(cols["normal_force"]["unit"], "N")
            self.assertEqual(cols["phase"]["codes"], ["separated", "stick", "slip"])
            self.assertTrue(all(isinstance(v, int) for v in cols["phase"]["values"]))
        name = sorted(doc["series"])[0]
        one = self.slice(0, "contact-forces", "?count=3&name=" + name.replace(":", "%3A"))
        self.assertEqual(list(one.json()["series"]), [name])

    def test_slice_errors(self):
        self.assertProblem(self.slice(2, "orbit"), 404, "not-found")
        self.assertProblem(self.slice(0, "orbit", "?element=nope"), 404, "not-found")
        self.assertProblem(self.s.get("/v1/jobs/%s/speeds/x/orbit" % self.id), 404, "not-found")
        self.assertProblem(self.slice(0, "velocity"), 404, "not-found")
        p = self.assertProblem(self.slice(0, "orbit", "?count=0"), 400, "bad-request")
        self.assertEqual(p["errors"][0]["parameter"], "count")
        p = self.assertProblem(self.slice(0, "orbit", "?stride=abc&start=-1"), 400, "bad-request")
        self.assertEqual({e["parameter"] for e in p["errors"]}, {"stride", "start"})
        p = self.assertProblem(self.slice(0, "orbit", "?limit=3"), 400, "bad-request")
        self.assertEqual(p["errors"][0]["parameter"], "limit")

    @unittest.skipIf(h5py is None, "python3-h5py is not installed")
    def test_hdf5_download_and_ranges(self):
        url = self.s.base + "/v1/jobs/%s/result.h5" % self.id
        path = os.path.join(self.tmp, "download.h5")
        head = curl("-D", "-", "-o", path, url).stdout.decode()
        self.assertIn("200 OK", head.splitlines()[0])
        headers = {l.split(":", 1)[0].lower(): l.split(":", 1)[1].strip()
                   for l in head.splitlines()[1:] if ":" in l}
        self.assertEqual(headers["content-type"], "application/x-hdf5")
        self.assertEqual(headers["accept-ranges"], "bytes")
        self.assertRegex(headers["content-disposition"], r'^attachment; filename="small-[0-9a-f]{8}\.h5"$')
        size = os.path.getsize(path)
        self.assertEqual(size, self.done["result_bytes"])
        self.assertEqual(int(headers["content-length"]), size)
        etag = headers["etag"]

        with h5py.File(path, "r") as f:
            self.assertEqual(f.attrs["format"], "rotordem-results")
            self.assertEqual(sorted(f["runs"].keys()), ["0", "1"])
            self.assertEqual(f["runs/1"].attrs["speed_rpm"], 3500.0)
            self.assertIn("sweep", f)
            x = f["runs/0/orbit/journal_left/x"]
            self.assertEqual(x.attrs["units"], "m")
            # The slice endpoint returns exactly the dataset's samples.
            doc = self.slice(0, "orbit", "?start=11&count=13&stride=17").json()
            self.assertEqual(doc["series"]["journal_left"]["columns"]["x"]["values"],
                             [float(v) for v in x[11:11 + 13 * 17:17]])
            self.assertEqual(doc["series"]["journal_left"]["total"], x.shape[0])

        with open(path, "rb") as f:
            data = f.read()
        part = curl("-D", "-", "-r", "100-199", url).stdout
        header, _, body = part.partition(b"\r\n\r\n")
        self.assertIn(b"206 Partial Content", header)
        self.assertIn(("Content-Range: bytes 100-199/%d" % size).encode(), header)
        self.assertEqual(body, data[100:200])
        suffix = self.s.get(url[len(self.s.base):], headers={"Range": "bytes=-64"})
        self.assertEqual(suffix.status, 206)
        self.assertEqual(suffix.body, data[-64:])
        tail = self.s.get(url[len(self.s.base):], headers={"Range": "bytes=%d-" % (size - 10)})
        self.assertEqual(tail.body, data[-10:])
        beyond = self.s.get(url[len(self.s.base):], headers={"Range": "bytes=%d-" % size})
        self.assertProblem(beyond, 416, "range-not-satisfiable")
        self.assertEqual(beyond.headers["content-range"], "bytes */%d" % size)
        several = self.s.get(url[len(self.s.base):], headers={"Range": "bytes=0-1,5-6"})
        self.assertEqual(several.status, 200)
        self.assertEqual(several.body, data)
        stale = self.s.get(url[len(self.s.base):],
                           headers={"Range": "bytes=0-9", "If-Range": '"stale"'})
        self.assertEqual(stale.status, 200)
        fresh = self.s.get(url[len(self.s.base):], headers={"Range": "bytes=0-9", "If-Range": etag})
        self.assertEqual(fresh.status, 206)
        self.assertEqual(self.s.get(url[len(self.s.base):],
                                    headers={"If-None-Match": etag}).status, 304)
        h = self.s.request("HEAD", url[len(self.s.base):])
        self.assertEqual(h.status, 200)
        self.assertEqual(h.body, b"")
        self.assertEqual(int(h.headers["content-length"]), size)

    def test_list_and_delete(self):
        page = self.s.get("/v1/jobs").json()
        self.assertEqual([j["id"] for j in page["jobs"]], [self.id])
        self.assertIsNone(page["next_cursor"])
        self.assertEqual(len(self.s.get("/v1/jobs?state=succeeded,failed").json()["jobs"]), 1)
        self.assertEqual(self.s.get("/v1/jobs?state=queued").json()["jobs"], [])
        p = self.assertProblem(self.s.get("/v1/jobs?state=done"), 400, "bad-request")
        self.assertEqual(p["errors"][0]["parameter"], "state")
        self.assertProblem(self.s.get("/v1/jobs?limit=0"), 400, "bad-request")

        job_dir = os.path.join(self.s.data_dir, "jobs", self.id)
        self.assertTrue(os.path.isfile(os.path.join(job_dir, "result.h5")))
        r = self.s.request("DELETE", "/v1/jobs/" + self.id)
        self.assertEqual(r.status, 204, r)
        self.assertFalse(os.path.exists(job_dir))
        self.assertProblem(self.s.get("/v1/jobs/" + self.id), 404, "not-found")
        self.assertProblem(self.s.get("/v1/jobs/%s/result.h5" % self.id), 404, "not-found")
        self.assertProblem(self.s.request("DELETE", "/v1/jobs/" + self.id), 404, "not-found")
        self.assertEqual(self.s.get("/v1/jobs").json()["jobs"], [])

    def test_paging(self):
        ids = [self.id]
        for i in range(4):
            r = self.s.submit(adiletta_job(name="p%d" % i, speeds=(3000.0,), revolutions=5,
                                           orbit=(), contacts=False))
            ids.append(r.json()["id"])
        newest_first = list(reversed(ids))
        seen = []
        url = "/v1/jobs?limit=2"
        while url:
            page = self.s.get(url).json()
            self.assertLessEqual(len(page["jobs"]), 2)
            seen += [j["id"] for j in page["jobs"]]
            url = page["links"].get("next")
        self.assertEqual(seen, newest_first)
        offset = self.s.get("/v1/jobs?limit=2&offset=3").json()
        self.assertEqual([j["id"] for j in offset["jobs"]], newest_first[3:5])
        for job_id in ids:
            self.s.wait_finished(job_id)


if __name__ == "__main__":
    unittest.main(verbosity=2)
