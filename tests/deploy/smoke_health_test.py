#!/usr/bin/python3
"""deploy/health/smoke_health.py against a real smoke-server on loopback, over TLS.

  smoke_health_test.py --smoke_server BINARY --openssl OPENSSL [unittest arguments]

The certificate is made at test time by the openssl CLI. The Agones SDK server is not available
here, so the sidecar test stands one up: a local HTTP server that records the REST calls
(POST /ready, POST /health) the real SDK server would receive.
"""

import argparse
import http.server
import os
import re
import signal
import subprocess
import sys
import tempfile
import threading
import time
import unittest

ARGS = None
HEALTH = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "deploy", "health",
                      "smoke_health.py")
TOKEN = "deploy-test-token-0123456789 instructor deploy-test\n"


class Server:
    """smoke-server on 127.0.0.1:0 with TLS; address() once it prints where it listens."""

    def __init__(self, tmp):
        self.log = open(os.path.join(tmp, "server.log"), "w+", encoding="utf-8")
        self.process = subprocess.Popen(
            [ARGS.smoke_server, "--listen=127.0.0.1:0", "--metrics_port=-1",
             f"--tls_cert_file={tmp}/cert.pem", f"--tls_key_file={tmp}/key.pem",
             f"--token_file={tmp}/tokens.txt", "--shutdown_grace_s=1"],
            stdout=subprocess.PIPE, stderr=self.log, text=True)
        line = self.process.stdout.readline()
        match = re.search(r"listening on (127\.0\.0\.1:\d+)", line)
        if match is None:
            self.stop()
            self.log.seek(0)
            raise RuntimeError(f"smoke-server did not start: {line!r} {self.log.read()}")
        self.address = match.group(1)

    def stop(self):
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGTERM)
        code = self.process.wait(timeout=30)
        self.process.stdout.close()
        self.log.close()
        return code


class FakeAgonesSdk:
    """Records the POSTs of the Agones SDK's REST API on an ephemeral loopback port."""

    def __init__(self):
        self.calls = []
        calls = self.calls

        class Handler(http.server.BaseHTTPRequestHandler):
            def do_POST(self):  # noqa: N802 (http.server's naming)
                length = int(self.headers.get("Content-Length", "0"))
                self.rfile.read(length)
                calls.append((time.monotonic(), self.path))
                self.send_response(200)
                self.send_header("Content-Type", "application/json")
                self.end_headers()
                self.wfile.write(b"{}")

            def log_message(self, *args):
                pass

        self.httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.port = self.httpd.server_address[1]
        self.thread = threading.Thread(target=self.httpd.serve_forever, daemon=True)
        self.thread.start()

    def paths(self):
        return [path for _, path in self.calls]

    def close(self):
        self.httpd.shutdown()
        self.httpd.server_close()


def health(*args, env=None):
    full_env = {k: v for k, v in os.environ.items() if not k.startswith("SMOKE_HEALTH_")}
    full_env.update(env or {})
    return subprocess.run([sys.executable, HEALTH] + list(args), capture_output=True, text=True,
                          timeout=60, env=full_env, check=False)


class SmokeHealthTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        tmp = cls.tmp.name
        subprocess.run(
            [ARGS.openssl, "req", "-x509", "-newkey", "rsa:2048", "-nodes", "-days", "1",
             "-subj", "/CN=smoke-server", "-addext", "subjectAltName=DNS:smoke-server",
             "-keyout", f"{tmp}/key.pem", "-out", f"{tmp}/cert.pem"],
            check=True, capture_output=True)
        with open(f"{tmp}/tokens.txt", "w", encoding="utf-8") as f:
            f.write(TOKEN)
        os.chmod(f"{tmp}/tokens.txt", 0o600)  # the server refuses a token file others may read
        cls.server = Server(tmp)
        cls.tls = ["--server", cls.server.address, "--tls_ca_file", f"{tmp}/cert.pem",
                   "--tls_server_name", "smoke-server"]

    @classmethod
    def tearDownClass(cls):
        cls.server.stop()
        cls.tmp.cleanup()

    def test_serving_server_exits_zero(self):
        result = health("check", *self.tls)
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assertIn("SERVING", result.stdout)
        result = health("check", *self.tls, "--service", "smoke.v1.SmokeService")
        self.assertEqual(result.returncode, 0, result.stderr)

    def test_unknown_service_is_not_serving(self):
        result = health("check", *self.tls, "--service", "no.such.Service")
        self.assertEqual(result.returncode, 1, result.stdout + result.stderr)
        self.assertIn("SERVICE_UNKNOWN", result.stdout)

    def test_environment_supplies_the_connection(self):
        result = health("check", env={
            "SMOKE_HEALTH_SERVER": self.server.address,
            "SMOKE_HEALTH_TLS_CA_FILE": f"{self.tmp.name}/cert.pem",
            "SMOKE_HEALTH_TLS_SERVER_NAME": "smoke-server"})
        self.assertEqual(result.returncode, 0, result.stderr)

    def test_certificate_checks_fail_the_call(self):
        wrong_name = self.tls[:-1] + ["other-name"]
        result = health("check", *wrong_name, "--timeout_s", "2")
        self.assertEqual(result.returncode, 3)
        self.assertIn("UNAVAILABLE", result.stderr)
        no_roots = health("check", "--server", self.server.address, "--timeout_s", "2")
        self.assertEqual(no_roots.returncode, 3, "a self-signed server passed the system roots")
        plaintext = health("check", "--insecure", "--server", self.server.address,
                           "--timeout_s", "2")
        self.assertEqual(plaintext.returncode, 3, "plaintext reached a TLS server")

    def test_usage_errors_exit_two(self):
        missing = health("check", *self.tls[:2], "--tls_ca_file", "/nonexistent/ca.pem")
        self.assertEqual(missing.returncode, 2)
        self.assertIn("--tls_ca_file: cannot read /nonexistent/ca.pem", missing.stderr)
        public = health("check", "--insecure", "--server", "192.0.2.1:50051")
        self.assertEqual(public.returncode, 2)
        self.assertIn("only for loopback", public.stderr)
        half = health("check", *self.tls, "--tls_cert_file", f"{self.tmp.name}/cert.pem")
        self.assertEqual(half.returncode, 2)
        self.assertEqual(health("agones", *self.tls).returncode, 2, "agones without an SDK port")
        self.assertEqual(health("check", "--timeout_s", "0").returncode, 2)

    def test_agones_sidecar_reports_ready_then_health_and_stops_when_the_server_stops(self):
        server = Server(self.tmp.name)
        sdk = FakeAgonesSdk()
        tls = [server.address if arg == self.server.address else arg for arg in self.tls]
        sidecar = subprocess.Popen(
            [sys.executable, HEALTH, "agones", *tls, "--period_s", "0.2", "--timeout_s", "2"],
            env={**os.environ, "AGONES_SDK_HTTP_PORT": str(sdk.port)},
            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        try:
            deadline = time.monotonic() + 20
            while sdk.paths().count("/health") < 3 and time.monotonic() < deadline:
                time.sleep(0.05)
            paths = sdk.paths()
            self.assertEqual(paths[0], "/ready", paths)
            self.assertEqual(paths.count("/ready"), 1, paths)
            self.assertGreaterEqual(paths.count("/health"), 3, paths)

            self.assertEqual(server.stop(), 0)
            time.sleep(0.5)  # a ping in flight when the server stopped may still land
            pings = len(sdk.calls)
            time.sleep(1.5)
            self.assertEqual(len(sdk.calls), pings, "health pings went on after the server stopped")
            self.assertIsNone(sidecar.poll(), "the sidecar exited instead of withholding pings")
        finally:
            sidecar.kill()
            _, stderr = sidecar.communicate(timeout=30)
            sdk.close()
        self.assertIn("game server Ready", stderr)
        self.assertIn("no health ping", stderr)

    def test_agones_sidecar_gives_up_when_the_server_never_serves(self):
        sdk = FakeAgonesSdk()
        try:
            # Port 1 on loopback: nothing listens there.
            result = subprocess.run(
                [sys.executable, HEALTH, "agones", "--server", "127.0.0.1:1", "--period_s", "0.1",
                 "--timeout_s", "0.5", "--ready_timeout_s", "1", "--sdk_port", str(sdk.port)],
                capture_output=True, text=True, timeout=60, check=False)
        finally:
            sdk.close()
        self.assertEqual(result.returncode, 3, result.stderr)
        self.assertIn("not SERVING within 1 s", result.stderr)
        self.assertEqual(sdk.paths(), [])


def main():
    global ARGS
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawTextHelpFormatter)
    parser.add_argument("--smoke_server", required=True, help="the built smoke-server")
    parser.add_argument("--openssl", required=True, help="the openssl CLI")
    ARGS, rest = parser.parse_known_args()
    unittest.main(argv=[sys.argv[0], "-v"] + rest)


if __name__ == "__main__":
    main()
