"""What the CLI prints depends on whether it writes to a terminal: `rotordem modes` prints a
table on a terminal and JSON into a pipe or file (or with --json); `rotordem sweep` draws its
progress bar with '\\r' only on a terminal and otherwise prints at most one line per 10 % of
the speeds. A terminal is a pseudo-terminal from util-linux's `script -qc`.
"""

import json
import os
import re
import shlex
import shutil
import subprocess
import tempfile
import unittest

import harness
from harness import EXAMPLES, adiletta_job

TIMEOUT = 120  # [s] per command
SCENE = os.path.join(EXAMPLES, "turbine_generator.json")
SPEEDS = 23     # a sweep where one line per speed would be more than ten lines


def run(args, **kw):
    return subprocess.run([harness.BINARY, *args], capture_output=True, timeout=TIMEOUT,
                          stdin=subprocess.DEVNULL, **kw)


def run_on_tty(args):
    """Runs the command with stdin, stdout and stderr on a pseudo-terminal; returns what the
    terminal showed (stdout and stderr together) and the exit status."""
    command = " ".join(shlex.quote(a) for a in [harness.BINARY, *args])
    r = subprocess.run(["script", "-qec", command, "/dev/null"], capture_output=True,
                       timeout=TIMEOUT, stdin=subprocess.DEVNULL)
    return r.stdout.decode(errors="replace"), r.returncode


def table_frequencies(text, title):
    """The frequency column of the table under the line starting with `title`."""
    lines = text.replace("\r\n", "\n").splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith(title))
    values = []
    for line in lines[start + 3:]:  # title, header, rule
        m = re.match(r"^\s+(\d+)\s+([0-9.]+)\s", line)
        if not m:
            break
        values.append(float(m.group(2)))
    return values


@unittest.skipIf(shutil.which("script") is None, "util-linux `script` is missing")
class ModesOutputTest(unittest.TestCase):
    def test_pipe_gets_json(self):
        r = run(["modes", SCENE])
        self.assertEqual(r.returncode, 0, r.stderr)
        report = json.loads(r.stdout)
        self.assertGreater(len(report["summary"]["lateral_hz"]), 3)

    def test_terminal_gets_a_table_with_the_same_numbers(self):
        report = json.loads(run(["modes", SCENE]).stdout)
        text, status = run_on_tty(["modes", SCENE])
        self.assertEqual(status, 0, text)
        self.assertNotIn("{", text)
        self.assertIn("frequency [Hz]", text)
        self.assertIn("FE check [Hz]", text)
        lateral = table_frequencies(text, "Lateral")
        torsional = table_frequencies(text, "Torsional")
        self.assertEqual(lateral, [round(f, 3) for f in report["summary"]["lateral_hz"]])
        self.assertEqual(torsional, [round(f, 3) for f in report["summary"]["torsional_hz"]])

    def test_flags_override_the_terminal_test(self):
        text, status = run_on_tty(["modes", SCENE, "--json", "--compact"])
        self.assertEqual(status, 0, text)
        self.assertIn("lateral_hz", json.loads(text.strip())["summary"])
        r = run(["modes", SCENE, "--table"])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn(b"frequency [Hz]", r.stdout)
        r = run(["modes", SCENE, "--table", "--json"])
        self.assertEqual(r.returncode, 2)
        self.assertIn(b"--json and --table", r.stderr)

    def test_help_documents_the_choice(self):
        r = run(["modes", "--help"])
        self.assertEqual(r.returncode, 0)
        text = " ".join(r.stdout.decode().split())
        self.assertIn("a table when stdout is a terminal", text)
        self.assertIn("--json", text)


@unittest.skipIf(shutil.which("script") is None, "util-linux `script` is missing")
class SweepProgressTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="rotordem-cli-tty-")
        cls.job = os.path.join(cls.tmp, "job.json")
        job = adiletta_job(name="tty", speeds=[3000.0 + 10.0 * i for i in range(SPEEDS)],
                           revolutions=12, discard=4, orbit=(), poincare=("journal_left",),
                           contacts=False)
        with open(cls.job, "w") as f:
            json.dump(job, f)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def sweep_args(self, *extra):
        return ["sweep", self.job, "--threads", "1", "--out",
                os.path.join(self.tmp, "out.json"), *extra]

    def test_log_file_gets_lines_not_frames(self):
        log_path = os.path.join(self.tmp, "sweep.log")
        with open(log_path, "wb") as log:
            r = subprocess.run([harness.BINARY, *self.sweep_args()], stdout=subprocess.DEVNULL,
                               stderr=log, stdin=subprocess.DEVNULL, timeout=TIMEOUT)
        self.assertEqual(r.returncode, 0)
        with open(log_path, "rb") as f:
            log = f.read().decode()
        self.assertNotIn("\r", log)
        lines = [line for line in log.splitlines() if line.startswith("rotordem sweep: ")]
        self.assertEqual(lines, log.splitlines(), log)  # nothing else
        self.assertLessEqual(len(lines), 11, log)
        self.assertGreaterEqual(len(lines), 2, log)
        self.assertTrue(lines[-1].startswith(f"rotordem sweep: {SPEEDS}/{SPEEDS} speeds (100 %)"),
                        log)

    def test_quiet_prints_nothing(self):
        r = run(self.sweep_args("--quiet"))
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(r.stderr, b"")

    def test_terminal_gets_the_bar(self):
        text, status = run_on_tty(self.sweep_args())
        self.assertEqual(status, 0, text)
        self.assertIn("\r[", text)
        self.assertRegex(text, r"\] %d/%d speeds" % (SPEEDS, SPEEDS))
        self.assertNotIn("rotordem sweep: ", text.split('{"')[0])  # no log lines on a terminal


if __name__ == "__main__":
    unittest.main(verbosity=2)
