#!/usr/bin/env python3
"""client/c/examples/ctypes_example.py against a real smoke-server process.

Usage (ctest runs it): ctypes_example_test.py SMOKE_SERVER LIBRARY EXAMPLE SCENARIO

Starts `smoke-server --insecure` on a free loopback port, runs the example with the built
libsmoke_client.so and scenarios/flat.textproto, and checks its output: the room's geometry,
frames in time order up to the duration with particles, a grid and the three spaces, the room
deleted, exit 0; and that an unknown room gives exit 3 with NOT_FOUND. Only the standard library
is needed: the example reaches the server through the C library alone.
"""

from __future__ import annotations

import re
import subprocess
import sys
import unittest

SERVER, LIBRARY, EXAMPLE, SCENARIO = sys.argv[1:5] if len(sys.argv) >= 5 else ("",) * 4
ROW = re.compile(r"^t\s+(\d+\.\d+) s  layer (\d+\.\d+) m  particles (\d+)/(\d+)  "
                 r"grid 50x12x25 sum (\d+)  spaces: bedroom [\d.]+, living [\d.]+, corridor")


def run_example(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, EXAMPLE, "--library", LIBRARY, *args],
                          capture_output=True, text=True, timeout=120)


class CtypesExampleTest(unittest.TestCase):
    server: subprocess.Popen[str]
    address: str

    @classmethod
    def setUpClass(cls) -> None:
        cls.server = subprocess.Popen(
            [SERVER, "--insecure", "--listen", "127.0.0.1:0", "--metrics_port", "-1",
             "--backend", "cpu"], stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
        assert cls.server.stdout is not None
        line = cls.server.stdout.readline()  # "smoke-server listening on 127.0.0.1:PORT, ..."
        match = re.search(r"listening on (127\.0\.0\.1:\d+)", line)
        if match is None:
            cls.server.kill()
            raise RuntimeError(f"smoke-server did not say where it listens: {line!r}")
        cls.address = match.group(1)

    @classmethod
    def tearDownClass(cls) -> None:
        cls.server.terminate()
        cls.server.wait(timeout=30)

    def test_creates_follows_and_deletes_a_room(self) -> None:
        result = run_example("--server", self.address, "--insecure", "--scenario", SCENARIO,
                             "--room", "ctypes", "--time_scale", "20", "--duration_s", "20")
        self.assertEqual(result.returncode, 0, result.stdout + result.stderr)
        out = result.stdout
        self.assertRegex(out, r"^libsmoke_client \d+\.\d+\.\d+\n")
        self.assertIn("room ctypes (flat): 10 x 2.4 x 5 m, 50 x 12 x 25 cells, 3 spaces, "
                      "2 solids, 3 openings, 4 probes", out)
        self.assertIn("opening bedroom_door: open, internal", out)
        self.assertIn("opening stair_door: shut, to the outside", out)
        rows = [m for m in map(ROW.match, out.splitlines()) if m is not None]
        self.assertGreaterEqual(len(rows), 5, out)
        times = [float(m.group(1)) for m in rows]
        self.assertEqual(times, sorted(times), "frames out of order")
        self.assertGreaterEqual(times[-1], 20.0)
        last = rows[-1]
        self.assertGreater(int(last.group(3)), 0, "no particles sent")
        self.assertGreater(int(last.group(5)), 0, "an empty grid")
        self.assertTrue(out.rstrip().endswith("deleted room ctypes"), out)

    def test_unknown_room_exits_3_with_not_found(self) -> None:
        result = run_example("--server", self.address, "--insecure", "--room", "nowhere")
        self.assertEqual(result.returncode, 3, result.stdout + result.stderr)
        self.assertIn("ctypes_example.py: NOT_FOUND:", result.stderr)


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1])
