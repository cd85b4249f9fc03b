"""`rotordem serve` flags and config file: --help documents every option, a flag overrides the
config file, and every bad flag or config entry is a message naming the option and a non-zero
exit."""

import json
import os
import re
import socket
import subprocess
import unittest

import harness
from harness import ServerTest, adiletta_job

OPTIONS = ["listen", "data", "workers", "threads-per-job", "io-threads", "handler-threads",
           "queue-size", "max-body-bytes", "max-header-bytes", "header-timeout", "body-timeout",
           "idle-timeout", "write-timeout", "drain-grace", "retry-after", "max-points",
           "max-attempts", "max-speeds", "max-revolutions", "max-steps", "max-output-points",
           "max-estimated-seconds", "tokens", "insecure-no-auth", "cors-origins", "broker",
           "shard-speeds", "max-result-bytes"]


def serve(*args, timeout=30):
    return subprocess.run([harness.BINARY, "serve", *args], capture_output=True, timeout=timeout,
                          stdin=subprocess.DEVNULL)


class CliTest(ServerTest):
    def test_help_documents_every_option(self):
        r = serve("--help")
        self.assertEqual(r.returncode, 0, r)
        text = r.stdout.decode()
        for option in OPTIONS:
            self.assertRegex(text, r"--%s [A-Za-z:,./\[\]]* +\[key \"%s\", default [^\]]+\]" % (
                re.escape(option), option.replace("-", "_")))
        self.assertIn("--config FILE", text)
        documented = set(re.findall(r"^  --([a-z-]+)", text, re.M)) - {"config", "help"}
        self.assertEqual(documented, set(OPTIONS))

    def test_bad_flags_name_the_option(self):
        cases = [(["--bogus", "1"], "--bogus"),
                 (["--workers", "-1"], "--workers"),
                 (["--workers", "many"], "--workers"),
                 (["--queue-size", "0"], "--queue-size"),
                 (["--listen", "localhost"], "--listen"),
                 (["--listen", "127.0.0.1:99999"], "--listen"),
                 (["--header-timeout", "0"], "--header-timeout"),
                 (["--max-steps", "nan"], "--max-steps"),
                 (["--data"], "--data"),
                 (["positional"], "positional")]
        for args, name in cases:
            with self.subTest(args=args):
                r = serve(*args, "--data", self.data_dir()) if args != ["--data"] else serve(*args)
                self.assertEqual(r.returncode, 2, r)
                self.assertIn(name, r.stderr.decode())
                self.assertFalse(os.path.exists(self.data_dir()), "started anyway")

    def test_bad_config_names_the_key(self):
        path = os.path.join(self.tmp, "config.json")
        cases = [('{"bogus": 1}', "/bogus"),
                 ('{"queue_size": "ten"}', "/queue_size"),
                 ('{"listen": 8080}', "/listen"),
                 ('{"workers": 1.5}', "/workers"),
                 ('{"max_points": 0}', "/max_points"),
                 ('{"workers": 1,}', "invalid JSON at byte"),
                 ('[1, 2]', "must be a JSON object")]
        for text, name in cases:
            with self.subTest(config=text):
                with open(path, "w") as f:
                    f.write(text)
                r = serve("--config", path, "--data", self.data_dir())
                self.assertEqual(r.returncode, 2, r)
                self.assertIn(name, r.stderr.decode())
                self.assertIn(path, r.stderr.decode())
        r = serve("--config", os.path.join(self.tmp, "missing.json"))
        self.assertEqual(r.returncode, 2)
        self.assertIn("cannot read", r.stderr.decode())

    def test_flags_override_the_config_file(self):
        path = os.path.join(self.tmp, "config.json")
        with open(path, "w") as f:
            json.dump({"max_points": 7, "queue_size": 3, "workers": 1, "retry_after": 9,
                       "listen": "127.0.0.1:1"}, f)
        # The harness adds --listen 127.0.0.1:0, which overrides the file's port 1.
        s = self.server("--config", path, "--max-points", "5")
        metrics = s.get("/metrics").body.decode()
        self.assertIn("rotordem_queue_capacity 3\n", metrics)
        self.assertIn("rotordem_workers 1\n", metrics)
        job_id = s.submit(adiletta_job()).json()["id"]
        s.wait_finished(job_id)
        doc = s.get("/v1/jobs/%s/speeds/0/orbit" % job_id).json()
        self.assertEqual(doc["max_points"], 5)
        self.assertEqual(doc["series"]["journal_left"]["count"], 5)

    def test_deploy_config_is_valid(self):
        path = os.path.join(harness.SOURCE_DIR, "deploy", "rotordem.json")
        with open(path) as f:
            keys = set(json.load(f))
        # listen, data, tokens (a secret's path) and broker (the redis service's address) are
        # given on the compose command line.
        self.assertEqual(keys, {o.replace("-", "_") for o in OPTIONS} -
                         {"listen", "data", "tokens", "broker"})
        s = self.server("--config", path)
        self.assertEqual(s.get("/readyz").status, 200)
        self.assertEqual(s.stop(), 0)

    def test_healthcheck(self):
        # The Dockerfile's HEALTHCHECK runs exactly this command: it must be dispatched.
        probe = subprocess.run([harness.BINARY, "healthcheck", "--help"], capture_output=True,
                               timeout=30)
        self.assertEqual(probe.returncode, 0, probe)
        self.assertIn(b"Usage: rotordem healthcheck", probe.stdout)
        s = self.server("--workers", "1")
        ok = subprocess.run([harness.BINARY, "healthcheck", "--listen", "127.0.0.1:%d" % s.port],
                            capture_output=True, timeout=30)
        self.assertEqual(ok.returncode, 0, ok)
        missing = subprocess.run([harness.BINARY, "healthcheck", "--listen",
                                  "127.0.0.1:%d" % s.port, "--path", "/nope"],
                                 capture_output=True, timeout=30)
        self.assertEqual(missing.returncode, 1, missing)
        self.assertIn(b"HTTP 404", missing.stderr)
        self.assertEqual(s.stop(), 0)
        down = subprocess.run([harness.BINARY, "healthcheck", "--listen",
                               "127.0.0.1:%d" % s.port, "--timeout", "2"],
                              capture_output=True, timeout=30)
        self.assertEqual(down.returncode, 1, down)

    def test_address_in_use(self):
        with socket.socket() as busy:
            busy.bind(("127.0.0.1", 0))
            busy.listen()
            port = busy.getsockname()[1]
            r = serve("--listen", "127.0.0.1:%d" % port, "--data", self.data_dir())
        self.assertEqual(r.returncode, 1, r)
        self.assertIn("cannot listen on 127.0.0.1:%d" % port, r.stderr.decode())


if __name__ == "__main__":
    unittest.main(verbosity=2)
