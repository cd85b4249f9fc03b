"""HTTP-level protection: header, body and idle keep-alive timeouts for slow or stalled clients,
bounded header and body sizes (431, 413, also for a client that sends its whole body first),
garbage requests (400), Expect: 100-continue, keep-alive."""

import http.client
import json
import socket
import subprocess
import time
import unittest

import harness
from harness import SharedServerTest

TIMEOUT = 1.0        # [s] header, body and idle timeouts of the server under test
MAX_BODY = 65536     # [bytes]
MAX_HEADER = 4096    # [bytes]
CLOSE_WITHIN = 5.0   # [s] a stalled connection must be closed by then


class HttpLimitsTest(SharedServerTest):
    server_args = ("--workers", "1", "--header-timeout", str(TIMEOUT), "--body-timeout",
                   str(TIMEOUT), "--idle-timeout", str(TIMEOUT), "--max-body-bytes",
                   str(MAX_BODY), "--max-header-bytes", str(MAX_HEADER))

    def connect(self):
        sock = socket.create_connection(("127.0.0.1", self.s.port), timeout=CLOSE_WITHIN + 5)
        return sock

    def closed_after(self, sock):
        """Seconds until the server closes `sock` (reads and drops any answer)."""
        start = time.monotonic()
        try:
            while sock.recv(65536):
                pass
        except (ConnectionResetError, socket.timeout):
            pass
        return time.monotonic() - start

    def test_idle_connection_is_closed(self):
        sock = self.connect()
        self.assertLess(self.closed_after(sock), CLOSE_WITHIN)
        sock.close()

    def test_stalled_header_is_timed_out(self):
        sock = self.connect()
        sock.sendall(b"GET /livez HTTP/1.1\r\nHost: x\r\n")
        self.assertLess(self.closed_after(sock), CLOSE_WITHIN)
        sock.close()

    def test_stalled_body_is_timed_out(self):
        sock = self.connect()
        sock.sendall(b"POST /v1/jobs HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
                     b"Content-Length: 1000\r\n\r\n{\"name\":")
        self.assertLess(self.closed_after(sock), CLOSE_WITHIN)
        sock.close()

    def test_keep_alive_then_idle_close(self):
        conn = http.client.HTTPConnection("127.0.0.1", self.s.port, timeout=10)
        for _ in range(3):
            conn.request("GET", "/livez")
            r = conn.getresponse()
            self.assertEqual((r.status, json.loads(r.read())), (200, {"status": "ok"}))
        sock = conn.sock
        self.assertLess(self.closed_after(sock), CLOSE_WITHIN)
        conn.close()

    def test_header_too_large(self):
        r = self.s.get("/livez", headers={"X-Big": "a" * (MAX_HEADER * 2)})
        self.assertProblem(r, 431, "header-too-large")

    def test_body_too_large_with_the_whole_body_sent(self):
        # http.client writes the whole body before it reads: the server answers 413 and keeps
        # reading (and dropping) until the client is done, so that it gets the answer. 4 MB is
        # more than the socket buffers hold, so without that the client would get a reset.
        body = b"[" + b"0," * (2 << 20) + b"0]"
        r = self.s.request("POST", "/v1/jobs", body=body,
                           headers={"Content-Type": "application/json"})
        p = self.assertProblem(r, 413, "body-too-large")
        self.assertEqual(p["instance"], "/v1/jobs")
        self.assertIn(str(MAX_BODY), p["detail"])
        self.assertEqual(r.headers.get("connection"), "close")

    def test_chunked_body_too_large(self):
        conn = http.client.HTTPConnection("127.0.0.1", self.s.port, timeout=30)
        chunks = (b"0," * 1024 for _ in range(2 * MAX_BODY // 2048 + 2))
        conn.request("POST", "/v1/jobs", body=chunks, encode_chunked=True,
                     headers={"Content-Type": "application/json",
                              "Transfer-Encoding": "chunked"})
        r = conn.getresponse()
        self.assertEqual(r.status, 413)
        self.assertEqual(json.loads(r.read())["type"], "/v1/problems/body-too-large")
        conn.close()

    def test_body_too_large_with_curl_expect_continue(self):
        body = "[" + "0," * MAX_BODY + "0]"
        r = subprocess.run(["curl", "-sS", "-o", "-", "-w", "\\n%{http_code}", "-X", "POST",
                            "-H", "Content-Type: application/json", "--data-binary", "@-",
                            self.s.base + "/v1/jobs"],
                           input=body.encode(), capture_output=True, timeout=30)
        out = r.stdout.decode()
        problem, status = out.rsplit("\n", 1)
        self.assertEqual(status, "413", r)
        self.assertEqual(json.loads(problem)["type"], "/v1/problems/body-too-large")

    def test_expect_continue_is_answered(self):
        job = json.dumps(harness.adiletta_job(name="expect"))
        self.assertGreater(len(job), 1024)  # curl sends Expect: 100-continue from 1 KiB
        start = time.monotonic()
        r = subprocess.run(["curl", "-sS", "-o", "/dev/null", "-w", "%{http_code}", "-X", "POST",
                            "-H", "Content-Type: application/json", "-H", "Expect: 100-continue",
                            "--expect100-timeout", "5", "--data-binary", "@-",
                            self.s.base + "/v1/jobs"],
                           input=job.encode(), capture_output=True, timeout=30)
        self.assertEqual(r.stdout, b"202", r)
        self.assertLess(time.monotonic() - start, 3.0, "curl waited for 100 Continue")

    def test_garbage_is_a_bad_request(self):
        sock = self.connect()
        sock.sendall(b"\x01\x02 nonsense\r\n\r\n")
        data = b""
        try:
            while True:
                chunk = sock.recv(65536)
                if not chunk:
                    break
                data += chunk
        except ConnectionResetError:
            pass
        sock.close()
        head, _, body = data.partition(b"\r\n\r\n")
        self.assertTrue(head.startswith(b"HTTP/1.1 400"), data)
        self.assertEqual(json.loads(body)["type"], "/v1/problems/bad-request")

    def test_still_serving(self):
        self.assertEqual(self.s.get("/livez").status, 200)


if __name__ == "__main__":
    unittest.main(verbosity=2)
