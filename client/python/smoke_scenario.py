#!/usr/bin/env python3
"""A scenario script for smoke-server, on Debian's python3-grpcio.

Connects to a smoke-server (TLS with a bearer token, or --insecure on loopback, as the C++
tools), creates a room from a scenario file (or a small built-in room), ignites a fire,
subscribes to the room's metrics frames and prints the smoke layer height over simulated time,
then deletes the room (unless --keep).

The stubs are generated from proto/ at build time (target smoke_python_stubs); put them on the
path first:

    PYTHONPATH=build/client/python/gen python3 client/python/smoke_scenario.py \\
        --server 127.0.0.1:50051 --insecure --time_scale 10 --duration_s 60

Output: one line "room ID: ..." when the room exists, "ignited FIRE at sim time T s", then a
table with one row per frame (sim time, layer height, particles, total HRR, the visibility at
each probe), and "deleted room ID" at the end.

Exit status: 0 success; 1 a scenario file that does not parse; 2 a usage error or an unreadable
file; 3 a gRPC error (printed with its code and details, e.g. UNAVAILABLE, UNAUTHENTICATED).
"""

from __future__ import annotations

import argparse
import math
import os
import sys
from collections.abc import Iterator, Sequence
from dataclasses import dataclass

import grpc
from google.protobuf import text_format

from smoke.v1 import frame_pb2, scenario_pb2, service_pb2, service_pb2_grpc

EXIT_OK = 0
EXIT_INVALID_SCENARIO = 1
EXIT_USAGE = 2
EXIT_RPC = 3
RPC_TIMEOUT_S = 10.0


class UsageError(Exception):
    """A bad argument or an unreadable file (exit 2)."""


class ScenarioError(Exception):
    """A scenario file that does not parse (exit 1)."""


@dataclass(frozen=True)
class Session:
    """A channel to the server and the metadata every call carries."""

    stub: service_pb2_grpc.SmokeServiceStub
    metadata: tuple[tuple[str, str], ...]


def read_file(path: str) -> bytes:
    """Returns the bytes of `path`; UsageError naming it when it cannot be read."""
    try:
        with open(path, "rb") as f:
            return f.read()
    except OSError as e:
        raise UsageError(f"{path}: {e.strerror}") from e


def read_token(args: argparse.Namespace) -> str:
    """The bearer token: the first non-empty, non-comment line's first word of --token_file,
    else $SMOKE_TOKEN, else none."""
    if args.token_file:
        for line in read_file(args.token_file).decode("utf-8", "replace").splitlines():
            line = line.strip()
            if line and not line.startswith("#"):
                return line.split()[0]
        raise UsageError(f"{args.token_file}: no token in the file")
    return os.environ.get("SMOKE_TOKEN", "")


def open_session(args: argparse.Namespace) -> Session:
    """Opens the channel (plaintext with --insecure, else TLS) to --server."""
    options: list[tuple[str, str]] = []
    if args.insecure:
        channel = grpc.insecure_channel(args.server)
    else:
        if bool(args.tls_cert_file) != bool(args.tls_key_file):
            raise UsageError("--tls_cert_file and --tls_key_file go together")
        credentials = grpc.ssl_channel_credentials(
            root_certificates=read_file(args.tls_ca_file) if args.tls_ca_file else None,
            private_key=read_file(args.tls_key_file) if args.tls_key_file else None,
            certificate_chain=read_file(args.tls_cert_file) if args.tls_cert_file else None,
        )
        if args.tls_server_name:
            options.append(("grpc.ssl_target_name_override", args.tls_server_name))
        channel = grpc.secure_channel(args.server, credentials, options=options)
    token = read_token(args)
    metadata = (("authorization", f"Bearer {token}"),) if token else ()
    return Session(service_pb2_grpc.SmokeServiceStub(channel), metadata)


def built_in_scenario() -> scenario_pb2.Scenario:
    """A 4 x 3 x 4 m room at 0.25 m cells with a 100 kW burner (not yet ignited) at the floor
    centre and a head-height probe: cheap enough for any server."""
    scenario = scenario_pb2.Scenario(name="python-room",
                                     description="smoke_scenario.py built-in room")
    room = scenario.room
    room.name = "room"
    room.size_m.x, room.size_m.y, room.size_m.z = 4.0, 3.0, 4.0
    room.cell_size_m = 0.25
    leak = room.openings.add(name="leak", kind=scenario_pb2.OPENING_KIND_VENT,
                             wall=scenario_pb2.WALL_X_MIN, open=True)
    leak.u_min_m, leak.u_max_m, leak.v_min_m, leak.v_max_m = 1.75, 2.25, 0.0, 0.25
    scenario.settings.backend = scenario_pb2.BACKEND_CPU
    fire = scenario.fires.add(name="burner", area_m2=0.25, ignited=False)
    fire.position_m.x, fire.position_m.y, fire.position_m.z = 2.0, 0.0, 2.0
    fire.hrr.steady.hrr_kw = 100.0
    fire.hrr.steady.ramp_s = 2.0
    probe = scenario.probes.add(name="head")
    probe.position_m.x, probe.position_m.y, probe.position_m.z = 1.125, 1.875, 1.125
    return scenario


def load_scenario(path: str) -> scenario_pb2.Scenario:
    """Parses a .textproto scenario; ScenarioError with the parser's line:col message."""
    text = read_file(path).decode("utf-8", "replace")
    scenario = scenario_pb2.Scenario()
    try:
        text_format.Parse(text, scenario)
    except text_format.ParseError as e:
        raise ScenarioError(f"{path}:{e}") from e
    return scenario


def create_room(session: Session, room_id: str, scenario: scenario_pb2.Scenario,
                time_scale: float | None) -> service_pb2.RoomInfo:
    request = service_pb2.CreateRoomRequest(room_id=room_id, scenario=scenario)
    if time_scale is not None:
        request.time_scale = time_scale
    return session.stub.CreateRoom(request, metadata=session.metadata, timeout=RPC_TIMEOUT_S)


def ignite(session: Session, room_id: str, fire: str) -> service_pb2.RoomStatus:
    request = service_pb2.IgniteFireRequest(room_id=room_id, fire=fire)
    return session.stub.IgniteFire(request, metadata=session.metadata, timeout=RPC_TIMEOUT_S)


def delete_room(session: Session, room_id: str) -> None:
    request = service_pb2.DeleteRoomRequest(room_id=room_id)
    session.stub.DeleteRoom(request, metadata=session.metadata, timeout=RPC_TIMEOUT_S)


def metrics_frames(session: Session, room_id: str, rate_hz: float,
                   wall_timeout_s: float) -> Iterator[frame_pb2.Frame]:
    """Yields the room's frames (metrics channel only) until the caller stops; the stream is
    cancelled when the generator is closed."""
    request = service_pb2.SubscribeRequest(room_id=room_id, channels=[service_pb2.CHANNEL_METRICS],
                                           rate_hz=rate_hz)
    stream = session.stub.Subscribe(request, metadata=session.metadata, timeout=wall_timeout_s)
    try:
        for response in stream:
            yield response.frame
    finally:
        stream.cancel()


def format_header(probes: Sequence[str]) -> str:
    columns = ["sim_s", "layer_height_m", "particles", "hrr_kw"] + [f"vis_{p}_m" for p in probes]
    return " ".join(f"{c:>14}" for c in columns)


def format_row(frame: frame_pb2.Frame) -> str:
    metrics = frame.metrics
    hrr_kw = sum(fire.hrr_kw for fire in metrics.fires)
    values = [f"{frame.time_s:14.2f}", f"{metrics.layer_height_m:14.3f}",
              f"{metrics.particles.alive:14d}", f"{hrr_kw:14.1f}"]
    values += [f"{probe.visibility_m:14.1f}" for probe in metrics.probes]
    return " ".join(values)


def play(args: argparse.Namespace) -> int:
    scenario = load_scenario(args.scenario) if args.scenario else built_in_scenario()
    if not scenario.fires:
        raise UsageError("the scenario has no fire to ignite")
    fire = args.fire or scenario.fires[0].name
    if fire not in [f.name for f in scenario.fires]:
        raise UsageError(f"--fire: no fire named {fire!r} in the scenario")
    room_id = args.room or scenario.name or "python-room"
    session = open_session(args)
    info = create_room(session, room_id, scenario, args.time_scale)
    try:
        print(f"room {info.room_id}: {info.size_m.x:g} x {info.size_m.y:g} x {info.size_m.z:g} m, "
              f"{info.nx} x {info.ny} x {info.nz} cells, backend {info.backend}, "
              f"time scale {info.status.time_scale:g}", flush=True)
        status = ignite(session, room_id, fire)
        print(f"ignited {fire} at sim time {status.sim_time_s:.2f} s", flush=True)
        print(format_header(list(info.probes)), flush=True)
        scale = info.status.time_scale if info.status.time_scale > 0 else 1.0
        wall_timeout_s = args.duration_s / scale + 30.0
        for frame in metrics_frames(session, room_id, args.rate_hz, wall_timeout_s):
            print(format_row(frame), flush=True)
            if frame.time_s >= args.duration_s:
                break
    finally:
        if args.keep:
            print(f"room {room_id} left on the server", flush=True)
        else:
            delete_room(session, room_id)
            print(f"deleted room {room_id}", flush=True)
    return EXIT_OK


def positive(text: str) -> float:
    """argparse type: a finite number > 0."""
    value = float(text)
    if not math.isfinite(value) or value <= 0.0:
        raise argparse.ArgumentTypeError(f"must be finite and > 0, got {text}")
    return value


def parse_args(argv: Sequence[str]) -> argparse.Namespace:
    parser = argparse.ArgumentParser(
        prog="smoke_scenario.py",
        description="Creates a smoke-server room, ignites a fire, prints the smoke layer height "
                    "over simulated time from the room's metrics frames, and deletes the room.",
        epilog="Exit status: 0 success, 1 a scenario file that does not parse, 2 a usage error "
               "or unreadable file, 3 a gRPC error (code and details printed).")
    parser.add_argument("--server", default="127.0.0.1:50051", help="smoke-server host:port")
    parser.add_argument("--insecure", action="store_true",
                        help="plaintext (the server's --insecure loopback mode); else TLS")
    parser.add_argument("--tls_ca_file", help="PEM roots for the server certificate")
    parser.add_argument("--tls_cert_file", help="PEM client certificate for mutual TLS")
    parser.add_argument("--tls_key_file", help="PEM private key of --tls_cert_file")
    parser.add_argument("--tls_server_name", help="name to check in the server certificate")
    parser.add_argument("--token_file", help="file with the bearer token (default: $SMOKE_TOKEN)")
    parser.add_argument("--scenario",
                        help="scenario .textproto (default: a built-in 4 x 3 x 4 m room)")
    parser.add_argument("--room", help="room id (default: the scenario's name)")
    parser.add_argument("--fire", help="fire to ignite (default: the scenario's first)")
    parser.add_argument("--time_scale", type=positive,
                        help="simulated seconds per wall second (default: the server's, real time)")
    parser.add_argument("--duration_s", type=positive, default=30.0,
                        help="simulated seconds to follow (default 30)")
    parser.add_argument("--rate_hz", type=positive, default=1.0,
                        help="metrics frames per simulated second (default 1)")
    parser.add_argument("--keep", action="store_true", help="leave the room on the server")
    return parser.parse_args(argv)


def main(argv: Sequence[str]) -> int:
    args = parse_args(argv)
    try:
        return play(args)
    except UsageError as e:
        print(f"smoke_scenario.py: {e}", file=sys.stderr)
        return EXIT_USAGE
    except ScenarioError as e:
        print(f"smoke_scenario.py: {e}", file=sys.stderr)
        return EXIT_INVALID_SCENARIO
    except grpc.RpcError as e:
        print(f"smoke_scenario.py: {e.code().name}: {e.details()}", file=sys.stderr)
        return EXIT_RPC


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
