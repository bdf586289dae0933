#!/usr/bin/env python3
"""Drives libsmoke_client.so (client/c/smoke_client.h) from Python's ctypes: no gRPC, no protobuf.

Usage:
  ctypes_example.py --library build/client/c/libsmoke_client.so --server 127.0.0.1:50051 \\
      --insecure [--token TOKEN] [--scenario scenarios/flat.textproto] [--room ctypes-demo] \\
      [--time_scale 20] [--duration_s 30]

With --scenario it creates the room from that file (and deletes it at the end); without, it
follows an existing room. It prints the room's geometry, then one row per frame taken: simulated
time, whole-room layer height, particles sent and alive, the density grid's dimensions and sum,
and each space's layer height. Exit 0 on success; on an error the library's status name and
message go to stderr and the exit status is 3.
"""

from __future__ import annotations

import argparse
import ctypes
import sys
import time

SMOKE_OK = 0
SMOKE_DEADLINE_EXCEEDED = 4
SMOKE_NO_NEW_FRAME = 100
SMOKE_NOT_IN_FRAME = 101


class SmokeError(Exception):
    """A status code other than SMOKE_OK, with the library's message."""


class ConnectOptions(ctypes.Structure):
    _fields_ = [("struct_size", ctypes.c_uint32), ("address", ctypes.c_char_p),
                ("insecure", ctypes.c_int), ("tls_ca_file", ctypes.c_char_p),
                ("tls_cert_file", ctypes.c_char_p), ("tls_key_file", ctypes.c_char_p),
                ("tls_server_name", ctypes.c_char_p), ("token", ctypes.c_char_p),
                ("connect_timeout_ms", ctypes.c_int32), ("rpc_timeout_ms", ctypes.c_int32)]


class Box(ctypes.Structure):
    _fields_ = [("min_m", ctypes.c_double * 3), ("max_m", ctypes.c_double * 3)]


class SubscribeSettings(ctypes.Structure):
    _fields_ = [("struct_size", ctypes.c_uint32), ("channels", ctypes.c_uint32),
                ("rate_hz", ctypes.c_double), ("lod", ctypes.c_uint32),
                ("has_region_of_interest", ctypes.c_int), ("region_of_interest", Box),
                ("particle_budget", ctypes.c_uint32), ("position_bits", ctypes.c_uint32),
                ("max_position_error_m", ctypes.c_double), ("heat_bits", ctypes.c_uint32),
                ("max_reconnect_attempts", ctypes.c_int32),
                ("connect_timeout_ms", ctypes.c_int32), ("max_kbit_per_s", ctypes.c_uint32)]


class RoomInfo(ctypes.Structure):
    _fields_ = [("room_id", ctypes.c_char_p), ("scenario_name", ctypes.c_char_p),
                ("backend", ctypes.c_char_p), ("size_m", ctypes.c_double * 3),
                ("cell_size_m", ctypes.c_double), ("cells", ctypes.c_uint32 * 3),
                ("dt_s", ctypes.c_double), ("particle_budget", ctypes.c_int64),
                ("space_count", ctypes.c_size_t), ("solid_count", ctypes.c_size_t),
                ("opening_count", ctypes.c_size_t), ("fire_count", ctypes.c_size_t),
                ("probe_count", ctypes.c_size_t)]


class Space(ctypes.Structure):
    _fields_ = [("name", ctypes.c_char_p), ("box", Box)]


class Opening(ctypes.Structure):
    _fields_ = [("name", ctypes.c_char_p), ("kind", ctypes.c_int), ("internal", ctypes.c_int),
                ("open", ctypes.c_int), ("box", Box), ("space_a", ctypes.c_char_p),
                ("space_b", ctypes.c_char_p)]


class FrameInfo(ctypes.Structure):
    _fields_ = [("room_id", ctypes.c_char_p), ("sequence", ctypes.c_uint64),
                ("stream_epoch", ctypes.c_uint64), ("tick", ctypes.c_uint64),
                ("time_s", ctypes.c_double), ("tick_time_unix_us", ctypes.c_int64),
                ("has_grid", ctypes.c_int), ("has_particles", ctypes.c_int)]


class Grid(ctypes.Structure):
    _fields_ = [("dims", ctypes.c_uint32 * 3), ("cell_size_m", ctypes.c_double),
                ("origin_m", ctypes.c_double * 3), ("lod", ctypes.c_uint32),
                ("room_cells", ctypes.c_uint32 * 3), ("max_abs_error", ctypes.c_double),
                ("density", ctypes.POINTER(ctypes.c_float))]


class Particles(ctypes.Structure):
    _fields_ = [("count", ctypes.c_size_t), ("positions_xyz", ctypes.POINTER(ctypes.c_float)),
                ("heat", ctypes.POINTER(ctypes.c_float)),
                ("soot_kg", ctypes.POINTER(ctypes.c_float)), ("weight", ctypes.c_double),
                ("alive", ctypes.c_uint64), ("max_position_error_m", ctypes.c_double)]


class Metrics(ctypes.Structure):
    _fields_ = [("layer_height_m", ctypes.c_double), ("particles_alive", ctypes.c_int64),
                ("particles_emitted", ctypes.c_int64), ("particles_exited", ctypes.c_int64),
                ("particles_refused", ctypes.c_int64), ("particles_sent", ctypes.c_int64),
                ("space_count", ctypes.c_size_t), ("probe_count", ctypes.c_size_t),
                ("fire_count", ctypes.c_size_t)]


class SpaceReading(ctypes.Structure):
    _fields_ = [("name", ctypes.c_char_p), ("layer_height_m", ctypes.c_double),
                ("layer_height_thermal_m", ctypes.c_double),
                ("upper_temperature_c", ctypes.c_double),
                ("lower_temperature_c", ctypes.c_double), ("soot_kg", ctypes.c_double)]


def load(path: str) -> ctypes.CDLL:
    """Loads the library and declares the signatures this example calls."""
    lib = ctypes.CDLL(path)
    handle = ctypes.c_void_p
    out = ctypes.POINTER(ctypes.c_void_p)
    signatures = {
        "smoke_client_version": (ctypes.c_char_p, []),
        "smoke_status_name": (ctypes.c_char_p, [ctypes.c_int]),
        "smoke_last_error_message": (ctypes.c_char_p, []),
        "smoke_connect_options_init": (None, [ctypes.POINTER(ConnectOptions)]),
        "smoke_connect": (ctypes.c_int, [ctypes.POINTER(ConnectOptions), out]),
        "smoke_connection_close": (None, [handle]),
        "smoke_connection_create_room": (ctypes.c_int, [handle, ctypes.c_char_p,
                                                        ctypes.c_char_p, ctypes.c_double]),
        "smoke_connection_delete_room": (ctypes.c_int, [handle, ctypes.c_char_p]),
        "smoke_connection_get_room": (ctypes.c_int, [handle, ctypes.c_char_p, out]),
        "smoke_room_release": (None, [handle]),
        "smoke_room_get_info": (ctypes.c_int, [handle, ctypes.POINTER(RoomInfo)]),
        "smoke_room_get_space": (ctypes.c_int, [handle, ctypes.c_size_t,
                                                ctypes.POINTER(Space)]),
        "smoke_room_get_opening": (ctypes.c_int, [handle, ctypes.c_size_t,
                                                  ctypes.POINTER(Opening)]),
        "smoke_subscribe_settings_init": (None, [ctypes.POINTER(SubscribeSettings)]),
        "smoke_subscribe": (ctypes.c_int, [handle, ctypes.c_char_p,
                                           ctypes.POINTER(SubscribeSettings), out]),
        "smoke_subscription_close": (None, [handle]),
        "smoke_subscription_take_frame": (ctypes.c_int, [handle, out]),
        "smoke_subscription_wait_frame": (ctypes.c_int, [handle, ctypes.c_int32]),
        "smoke_frame_release": (None, [handle]),
        "smoke_frame_get_info": (ctypes.c_int, [handle, ctypes.POINTER(FrameInfo)]),
        "smoke_frame_get_grid": (ctypes.c_int, [handle, ctypes.POINTER(Grid)]),
        "smoke_frame_get_particles": (ctypes.c_int, [handle, ctypes.POINTER(Particles)]),
        "smoke_frame_get_metrics": (ctypes.c_int, [handle, ctypes.POINTER(Metrics)]),
        "smoke_frame_get_space": (ctypes.c_int, [handle, ctypes.c_size_t,
                                                 ctypes.POINTER(SpaceReading)]),
    }
    for name, (restype, argtypes) in signatures.items():
        function = getattr(lib, name)
        function.restype = restype
        function.argtypes = argtypes
    return lib


class Client:
    """The few calls this example needs, each raising SmokeError on a failure."""

    def __init__(self, lib: ctypes.CDLL) -> None:
        self.lib = lib

    def check(self, code: int, *allowed: int) -> int:
        if code == SMOKE_OK or code in allowed:
            return code
        name = self.lib.smoke_status_name(code).decode()
        raise SmokeError(f"{name}: {self.lib.smoke_last_error_message().decode()}")

    def connect(self, address: str, insecure: bool, token: str | None) -> ctypes.c_void_p:
        options = ConnectOptions()
        self.lib.smoke_connect_options_init(ctypes.byref(options))
        options.address = address.encode()
        options.insecure = 1 if insecure else 0
        options.token = token.encode() if token else None
        connection = ctypes.c_void_p()
        self.check(self.lib.smoke_connect(ctypes.byref(options), ctypes.byref(connection)))
        return connection

    def print_room(self, connection: ctypes.c_void_p, room_id: str) -> None:
        room = ctypes.c_void_p()
        self.check(self.lib.smoke_connection_get_room(connection, room_id.encode(),
                                                      ctypes.byref(room)))
        try:
            info = RoomInfo()
            self.check(self.lib.smoke_room_get_info(room, ctypes.byref(info)))
            size = " x ".join(f"{v:g}" for v in info.size_m)
            cells = " x ".join(str(v) for v in info.cells)
            print(f"room {info.room_id.decode()} ({info.scenario_name.decode()}): {size} m, "
                  f"{cells} cells, {info.space_count} spaces, {info.solid_count} solids, "
                  f"{info.opening_count} openings, {info.probe_count} probes")
            for i in range(info.space_count):
                space = Space()
                self.check(self.lib.smoke_room_get_space(room, i, ctypes.byref(space)))
                print(f"  space {space.name.decode()}: "
                      f"{tuple(space.box.min_m)} .. {tuple(space.box.max_m)}")
            for i in range(info.opening_count):
                opening = Opening()
                self.check(self.lib.smoke_room_get_opening(room, i, ctypes.byref(opening)))
                state = "open" if opening.open else "shut"
                print(f"  opening {opening.name.decode()}: {state}, "
                      f"{'internal' if opening.internal else 'to the outside'}")
        finally:
            self.lib.smoke_room_release(room)

    def print_frame(self, frame: ctypes.c_void_p) -> float:
        """One row for the frame; returns its simulated time."""
        info, metrics, grid, particles = FrameInfo(), Metrics(), Grid(), Particles()
        self.check(self.lib.smoke_frame_get_info(frame, ctypes.byref(info)))
        self.check(self.lib.smoke_frame_get_metrics(frame, ctypes.byref(metrics)))
        grid_text = "no grid"
        if self.check(self.lib.smoke_frame_get_grid(frame, ctypes.byref(grid)),
                      SMOKE_NOT_IN_FRAME) == SMOKE_OK:
            cells = grid.dims[0] * grid.dims[1] * grid.dims[2]
            total = sum(grid.density[i] for i in range(cells))  # ctypes pointer: no copy made
            grid_text = f"grid {grid.dims[0]}x{grid.dims[1]}x{grid.dims[2]} sum {total:.0f}"
        sent = 0
        if self.check(self.lib.smoke_frame_get_particles(frame, ctypes.byref(particles)),
                      SMOKE_NOT_IN_FRAME) == SMOKE_OK:
            sent = particles.count
        spaces = []
        for i in range(metrics.space_count):
            space = SpaceReading()
            self.check(self.lib.smoke_frame_get_space(frame, i, ctypes.byref(space)))
            spaces.append(f"{space.name.decode()} {space.layer_height_m:.2f}")
        print(f"t {info.time_s:7.2f} s  layer {metrics.layer_height_m:.2f} m  particles "
              f"{sent}/{metrics.particles_alive}  {grid_text}  spaces: {', '.join(spaces)}")
        return info.time_s

    def follow(self, connection: ctypes.c_void_p, room_id: str, duration_s: float) -> int:
        """Takes frames as a game loop would until duration_s simulated seconds; frames seen."""
        settings = SubscribeSettings()
        self.lib.smoke_subscribe_settings_init(ctypes.byref(settings))
        settings.rate_hz = 1.0
        subscription = ctypes.c_void_p()
        self.check(self.lib.smoke_subscribe(connection, room_id.encode(), ctypes.byref(settings),
                                            ctypes.byref(subscription)))
        frames = 0
        try:
            self.check(self.lib.smoke_subscription_wait_frame(subscription, 20000))
            while True:
                frame = ctypes.c_void_p()
                code = self.check(self.lib.smoke_subscription_take_frame(
                    subscription, ctypes.byref(frame)), SMOKE_NO_NEW_FRAME)
                if code == SMOKE_NO_NEW_FRAME:
                    time.sleep(0.01)  # a game would render its next frame here
                    continue
                try:
                    frames += 1
                    if self.print_frame(frame) >= duration_s:
                        return frames
                finally:
                    self.lib.smoke_frame_release(frame)
        finally:
            self.lib.smoke_subscription_close(subscription)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--library", required=True, help="path of libsmoke_client.so")
    parser.add_argument("--server", required=True, help="host:port of the smoke-server")
    parser.add_argument("--insecure", action="store_true", help="plaintext (loopback)")
    parser.add_argument("--token", help="bearer token")
    parser.add_argument("--scenario", help="create the room from this scenario file")
    parser.add_argument("--room", default="ctypes-demo", help="room id")
    parser.add_argument("--time_scale", type=float, default=20.0, help="of a created room")
    parser.add_argument("--duration_s", type=float, default=30.0, help="simulated seconds")
    args = parser.parse_args()

    client = Client(load(args.library))
    print(f"libsmoke_client {client.lib.smoke_client_version().decode()}")
    connection = None
    try:
        connection = client.connect(args.server, args.insecure, args.token)
        if args.scenario:
            with open(args.scenario, "rb") as f:
                client.check(client.lib.smoke_connection_create_room(
                    connection, args.room.encode(), f.read(), args.time_scale))
        client.print_room(connection, args.room)
        frames = client.follow(connection, args.room, args.duration_s)
        print(f"{frames} frames taken")
        if args.scenario:
            client.check(client.lib.smoke_connection_delete_room(connection, args.room.encode()))
            print(f"deleted room {args.room}")
        return 0
    except SmokeError as error:
        print(f"ctypes_example.py: {error}", file=sys.stderr)
        return 3
    finally:
        if connection is not None:
            client.lib.smoke_connection_close(connection)


if __name__ == "__main__":
    sys.exit(main())
