"""`pip install ./clients/python` works offline with Debian's pip and setuptools, as the README
says: into a venv made with --system-site-packages (it sees Debian's numpy and setuptools;
Debian 12's pip refuses to install into the system Python, PEP 668), with --no-build-isolation
(build with the installed setuptools instead of fetching it) and --no-index (no network).
The installed package, not the clone, is then imported from another directory: it carries
py.typed and its version.

Skips (exit 77) when python3-venv or setuptools is missing.
"""

import os
import shutil
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
PACKAGE = os.path.dirname(HERE)
TIMEOUT = 240  # [s] a pip install on a loaded 2-core machine


class InstallTest(unittest.TestCase):
    def test_offline_install_into_a_venv(self):
        tmp = tempfile.mkdtemp(prefix="rotordem-client-install-")
        try:
            # A copy, so that the build leaves nothing in the clone.
            source = os.path.join(tmp, "src")
            shutil.copytree(PACKAGE, source,
                            ignore=shutil.ignore_patterns("build", "*.egg-info", "__pycache__"))
            venv = os.path.join(tmp, "venv")
            subprocess.run([sys.executable, "-m", "venv", "--system-site-packages", venv],
                           check=True, timeout=TIMEOUT)
            python = os.path.join(venv, "bin", "python")
            r = subprocess.run([python, "-m", "pip", "install", "--no-build-isolation",
                                "--no-index", "--disable-pip-version-check", "-q", source],
                               capture_output=True, text=True, timeout=TIMEOUT)
            self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
            probe = ("import os, rotordem; d = os.path.dirname(rotordem.__file__); "
                     "print(d); print(rotordem.__version__); "
                     "print(os.path.exists(os.path.join(d, 'py.typed')))")
            r = subprocess.run([python, "-c", probe], capture_output=True, text=True, cwd=tmp,
                               timeout=60)
            self.assertEqual(r.returncode, 0, r.stderr)
            where, version, typed = r.stdout.split()
            self.assertTrue(where.startswith(venv), where)
            self.assertEqual(version, "0.1.0")
            self.assertEqual(typed, "True")
        finally:
            shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    try:
        import ensurepip  # noqa: F401  (python3-venv)
        import setuptools  # noqa: F401
    except ImportError as e:
        print(f"SKIP: {e.name} is missing (Debian: apt-get install python3-venv "
              f"python3-setuptools python3-pip)")
        sys.exit(77)
    unittest.main(verbosity=2)
