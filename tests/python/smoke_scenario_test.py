#!/usr/bin/env python3
"""End-to-end test of client/python/smoke_scenario.py against a real smoke-server process.

Usage (ctest runs it): smoke_scenario_test.py SMOKE_SERVER SCRIPT STUBS_DIR

Starts `smoke-server --insecure` on a free loopback port, runs the script with PYTHONPATH at
the generated stubs, and checks its output: the room is created, the fire ignited, a layer
height below the ceiling is printed after some simulated seconds, the room is deleted, and the
script exits 0; that an unreachable server gives exit 3 with the gRPC code; and, against a
server with a token file, that the token from --token_file is sent and a missing or too small
token gives UNAUTHENTICATED or PERMISSION_DENIED.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import tempfile
import unittest

SERVER, SCRIPT, STUBS = sys.argv[1:4] if len(sys.argv) >= 4 else ("", "", "")
CEILING_M = 3.0  # the script's built-in room is 3 m high
ROW = re.compile(r"^\s*(\d+\.\d+)\s+(\d+\.\d+)\s+(\d+)\s+(\d+\.\d+)")


def run_script(*args: str, timeout_s: float = 120.0) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ, PYTHONPATH=STUBS)
    env.pop("SMOKE_TOKEN", None)
    return subprocess.run([sys.executable, SCRIPT, *args], env=env, capture_output=True,
                          text=True, timeout=timeout_s)


def start_server(*extra: str) -> tuple[subprocess.Popen[str], str]:
    """Starts smoke-server --insecure on a free loopback port; returns it and its address."""
    server = subprocess.Popen(
        [SERVER, "--insecure", "--listen", "127.0.0.1:0", "--metrics_port", "-1", *extra],
        stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    assert server.stdout is not None
    line = server.stdout.readline()  # "smoke-server listening on 127.0.0.1:PORT, ..."
    match = re.search(r"listening on (127\.0\.0\.1:\d+)", line)
    if match is None:
        server.kill()
        raise RuntimeError(f"smoke-server did not say where it listens: {line!r}")
    return server, match.group(1)


def stop_server(server: subprocess.Popen[str]) -> None:
    server.terminate()
    server.wait(timeout=30)


class SmokeScenarioScriptTest(unittest.TestCase):
    server: subprocess.Popen[str]
    address: str

    @classmethod
    def setUpClass(cls) -> None:
        cls.server, cls.address = start_server()

    @classmethod
    def tearDownClass(cls) -> None:
        stop_server(cls.server)

    def test_prints_layer_height_below_the_ceiling_and_deletes_the_room(self) -> None:
        result = run_script("--server", self.address, "--insecure", "--room", "py-test",
                            "--time_scale", "10", "--duration_s", "20", "--rate_hz", "1")
        self.assertEqual(result.returncode, 0, result.stdout + result.stderr)
        out = result.stdout
        self.assertIn("room py-test: 4 x 3 x 4 m, 16 x 12 x 16 cells", out)
        self.assertRegex(out, r"ignited burner at sim time \d+\.\d+ s")
        self.assertIn("layer_height_m", out)
        rows = [(float(m.group(1)), float(m.group(2))) for m in map(ROW.match, out.splitlines())
                if m is not None]
        self.assertGreaterEqual(len(rows), 10, out)
        times = [t for t, _ in rows]
        self.assertEqual(times, sorted(times), "frames out of order")
        self.assertGreaterEqual(times[-1], 20.0)
        # A 100 kW fire in a 48 m3 room: a layer well below the ceiling after 15 s.
        late = [h for t, h in rows if t >= 15.0]
        self.assertTrue(late, out)
        for height in late:
            self.assertGreater(height, 0.0, out)
            self.assertLess(height, CEILING_M - 0.5, out)
        self.assertTrue(out.rstrip().endswith("deleted room py-test"), out)

    def test_unreachable_server_exits_3_with_the_grpc_code(self) -> None:
        result = run_script("--server", "127.0.0.1:1", "--insecure", "--duration_s", "1",
                            timeout_s=60.0)
        self.assertEqual(result.returncode, 3, result.stdout + result.stderr)
        self.assertIn("smoke_scenario.py: UNAVAILABLE:", result.stderr)

    def test_help_documents_the_flags(self) -> None:
        result = run_script("--help")
        self.assertEqual(result.returncode, 0)
        for flag in ("--server", "--insecure", "--tls_ca_file", "--token_file", "--scenario",
                     "--duration_s"):
            self.assertIn(flag, result.stdout)


class SmokeScenarioTokenTest(unittest.TestCase):
    """A server with a token file: the script's bearer token decides what it may do."""

    INSTRUCTOR = "instructor-token-0123456789"
    OBSERVER = "observer-token-0123456789ab"
    server: subprocess.Popen[str]
    address: str
    directory: tempfile.TemporaryDirectory[str]

    @classmethod
    def setUpClass(cls) -> None:
        cls.directory = tempfile.TemporaryDirectory()
        tokens = os.path.join(cls.directory.name, "tokens")
        with open(tokens, "w") as f:
            f.write(f"# test tokens\n{cls.INSTRUCTOR} instructor alice\n"
                    f"{cls.OBSERVER} observer bob\n")
        os.chmod(tokens, 0o600)  # the server refuses a token file others may read
        cls.server, cls.address = start_server("--token_file", tokens)

    @classmethod
    def tearDownClass(cls) -> None:
        stop_server(cls.server)
        cls.directory.cleanup()

    def token_file(self, token: str) -> str:
        path = os.path.join(self.directory.name, f"token-{token[:8]}")
        with open(path, "w") as f:
            f.write(f"# a comment line first\n{token}\n")
        return path

    def test_instructor_token_file_is_sent(self) -> None:
        result = run_script("--server", self.address, "--insecure", "--room", "py-token",
                            "--token_file", self.token_file(self.INSTRUCTOR),
                            "--time_scale", "10", "--duration_s", "2")
        self.assertEqual(result.returncode, 0, result.stdout + result.stderr)
        self.assertIn("deleted room py-token", result.stdout)

    def test_missing_token_is_unauthenticated(self) -> None:
        result = run_script("--server", self.address, "--insecure", "--duration_s", "2")
        self.assertEqual(result.returncode, 3, result.stdout + result.stderr)
        self.assertIn("smoke_scenario.py: UNAUTHENTICATED:", result.stderr)

    def test_observer_token_may_not_create_rooms(self) -> None:
        result = run_script("--server", self.address, "--insecure", "--duration_s", "2",
                            "--token_file", self.token_file(self.OBSERVER))
        self.assertEqual(result.returncode, 3, result.stdout + result.stderr)
        self.assertIn("smoke_scenario.py: PERMISSION_DENIED:", result.stderr)


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=2)
