"""`rotordem continue` and `rotordem modes --rpm FROM:TO:STEP`: bad options are named with a
non-zero exit; a short continuation of the bundled rig returns a branch with its period
doubling; the Campbell diagram finds the rig's stability threshold."""

import json
import os
import subprocess
import unittest

import harness

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
RIG = os.path.join(ROOT, "api", "examples", "adiletta_rig.json")


def run(*args, timeout=120):
    return subprocess.run([harness.BINARY, *args], capture_output=True, timeout=timeout,
                          stdin=subprocess.DEVNULL)


class AnalysisCliTest(unittest.TestCase):
    def test_continue_bad_options_are_named(self):
        cases = [([RIG, "--to", "4000"], "--from"),
                 ([RIG, "--from", "3000"], "--to"),
                 ([RIG, "--from", "-1", "--to", "4000"], "--from"),
                 ([RIG, "--from", "3000", "--to", "3000"], "--to"),
                 ([RIG, "--from", "3000", "--to", "4000", "--period", "0"], "--period"),
                 ([RIG, "--from", "3000", "--to", "4000", "--tolerance-rpm", "0"], "--tolerance-rpm"),
                 (["--from", "3000", "--to", "4000"], "SCENE.json")]
        for args, name in cases:
            r = run("continue", *args)
            self.assertEqual(r.returncode, 2, (args, r))
            self.assertIn(name, r.stderr.decode(), args)

    def test_continue_invalid_scene_names_the_field(self):
        bad = os.path.join(ROOT, "api", "examples", "invalid", "duplicate_element_name.json")
        r = run("continue", bad, "--from", "3000", "--to", "4000")
        self.assertEqual(r.returncode, 1, r)
        self.assertIn("/", r.stderr.decode())

    def test_continue_rig_finds_the_period_doubling(self):
        r = run("continue", RIG, "--from", "3700", "--to", "3900", "--compact")
        self.assertEqual(r.returncode, 0, r)
        out = json.loads(r.stdout)
        types = [b["type"] for b in out["bifurcations"]]
        self.assertEqual(types, ["period_doubling"])
        self.assertAlmostEqual(out["bifurcations"][0]["speed_rpm"], 3825.88, delta=0.01)
        self.assertTrue(out["reached_end"])
        self.assertTrue(out["branch"][0]["stable"])
        self.assertFalse(out["branch"][-1]["stable"])

    def test_campbell_bad_grid_is_named(self):
        for grid in ["3000:2000:100", "3000:4000:0", "a:b:c", "3000:4000"]:
            r = run("modes", RIG, "--rpm", grid)
            self.assertEqual(r.returncode, 2, (grid, r))
            self.assertIn("--rpm", r.stderr.decode())
        r = run("modes", RIG, "--rpm", "3000:4000:500", "--orders", "x")
        self.assertEqual(r.returncode, 2, r)
        self.assertIn("--orders", r.stderr.decode())

    def test_campbell_rig_threshold(self):
        r = run("modes", RIG, "--rpm", "6000:7500:500", "--compact")
        self.assertEqual(r.returncode, 0, r)
        c = json.loads(r.stdout)["campbell"]
        self.assertEqual(len(c["speeds"]), 4)
        self.assertAlmostEqual(c["stability_threshold"]["speed_rpm"], 6936.9, delta=1.0)


if __name__ == "__main__":
    unittest.main()
