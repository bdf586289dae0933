#!/usr/bin/python3
"""smoke-health: asks a smoke-server for its grpc.health.v1 status, over TLS or plaintext.

  smoke-health check  [connection flags] [--service NAME] [--timeout_s S]
  smoke-health agones [connection flags] [--sdk_port PORT] [--period_s S] [--ready_timeout_s S]

`check` makes one Health/Check call and exits 0 when the server answers SERVING, 1 when it
answers anything else (NOT_SERVING while it shuts down, SERVICE_UNKNOWN), 2 on a usage error and
3 when the call fails (no server, TLS handshake refused, deadline). Docker's HEALTHCHECK and
Kubernetes exec probes use it: the kubelet's native `grpc:` probe speaks plaintext only, and
smoke-server serves TLS on every non-loopback address.

`agones` is the sidecar of deploy/agones/fleet.yaml: it checks the server every --period_s; at
the first SERVING answer it tells the Agones SDK server (REST, on localhost:--sdk_port,
$AGONES_SDK_HTTP_PORT) that the game server is Ready, then sends a Health ping after every
SERVING answer. When the server stops answering SERVING the pings stop, and Agones marks the
game server Unhealthy after the fleet's health.failureThreshold. It exits 3 if the server is not
SERVING within --ready_timeout_s of the start, so the pod restarts the sidecar.

Connection flags are those of the client tools (client/tools/connection_flags.h): --server
host:port, --insecure, --tls_ca_file, --tls_cert_file, --tls_key_file, --tls_server_name. Each
defaults to an environment variable, so that an image's HEALTHCHECK or a pod's probe can say
just `smoke-health check`: SMOKE_HEALTH_SERVER, SMOKE_HEALTH_INSECURE (1 or true),
SMOKE_HEALTH_TLS_CA_FILE, SMOKE_HEALTH_TLS_CERT_FILE, SMOKE_HEALTH_TLS_KEY_FILE,
SMOKE_HEALTH_TLS_SERVER_NAME.
Health needs no bearer token. Needs only Debian's python3-grpcio (no generated stubs: the two
messages are encoded by hand below).
"""

import argparse
import os
import sys
import time
import urllib.error
import urllib.request

EXIT_SERVING = 0
EXIT_NOT_SERVING = 1
EXIT_USAGE = 2
EXIT_FAILED = 3

# grpc.health.v1.HealthCheckResponse.ServingStatus
STATUS_NAMES = {0: "UNKNOWN", 1: "SERVING", 2: "NOT_SERVING", 3: "SERVICE_UNKNOWN"}
SERVING = 1


def _varint(value):
    out = bytearray()
    while True:
        byte = value & 0x7F
        value >>= 7
        if value:
            out.append(byte | 0x80)
        else:
            out.append(byte)
            return bytes(out)


def encode_request(service):
    """HealthCheckRequest{service = 1}: empty for the server's overall status."""
    name = service.encode("utf-8")
    return b"" if not name else b"\x0a" + _varint(len(name)) + name


def decode_status(data):
    """HealthCheckResponse{status = 1 (enum)}: the status, UNKNOWN (0) when absent."""
    status = 0
    i = 0
    while i < len(data):
        key, i = _read_varint(data, i)
        field, wire_type = key >> 3, key & 7
        if wire_type == 0:
            value, i = _read_varint(data, i)
            if field == 1:
                status = value
        elif wire_type == 2:
            length, i = _read_varint(data, i)
            i += length
        elif wire_type == 1:
            i += 8
        elif wire_type == 5:
            i += 4
        else:
            raise ValueError(f"HealthCheckResponse: wire type {wire_type} at byte {i}")
        if i > len(data):
            raise ValueError("HealthCheckResponse: truncated")
    return status


def _read_varint(data, i):
    value = 0
    shift = 0
    while True:
        if i >= len(data) or shift > 63:
            raise ValueError("HealthCheckResponse: truncated varint")
        byte = data[i]
        i += 1
        value |= (byte & 0x7F) << shift
        shift += 7
        if not byte & 0x80:
            return value, i


def _read(path, flag):
    try:
        with open(path, "rb") as f:
            return f.read()
    except OSError as e:
        raise UsageError(f"{flag}: cannot read {path}: {e.strerror}") from e


class UsageError(Exception):
    pass


def open_channel(args):
    os.environ.setdefault("GRPC_VERBOSITY", "NONE")  # our one-line summary says why
    import grpc  # Imported here so that --help works without python3-grpcio.

    if args.insecure:
        host = args.server.rsplit(":", 1)[0].strip("[]")
        if host not in ("127.0.0.1", "localhost", "::1"):
            raise UsageError(f"--insecure: only for loopback addresses, got {args.server!r}")
        return grpc.insecure_channel(args.server)
    if bool(args.tls_cert_file) != bool(args.tls_key_file):
        raise UsageError("--tls_cert_file and --tls_key_file go together (mutual TLS)")
    credentials = grpc.ssl_channel_credentials(
        root_certificates=_read(args.tls_ca_file, "--tls_ca_file") if args.tls_ca_file else None,
        private_key=_read(args.tls_key_file, "--tls_key_file") if args.tls_key_file else None,
        certificate_chain=_read(args.tls_cert_file, "--tls_cert_file")
        if args.tls_cert_file
        else None,
    )
    options = []
    if args.tls_server_name:
        options.append(("grpc.ssl_target_name_override", args.tls_server_name))
    return grpc.secure_channel(args.server, credentials, options=options)


def check_once(channel, service, timeout_s):
    """Returns (status, error): the ServingStatus, or None and why the call failed."""
    import grpc

    call = channel.unary_unary(
        "/grpc.health.v1.Health/Check", request_serializer=None, response_deserializer=None
    )
    try:
        return decode_status(call(encode_request(service), timeout=timeout_s)), None
    except grpc.RpcError as e:
        if e.code() == grpc.StatusCode.NOT_FOUND:  # what Health/Check answers for a name it lacks
            return 3, None
        return None, f"{e.code().name}: {e.details()}"
    except ValueError as e:
        return None, str(e)


def run_check(args):
    with open_channel(args) as channel:
        status, error = check_once(channel, args.service, args.timeout_s)
    if status is None:
        print(f"smoke-health: {args.server}: {error}", file=sys.stderr)
        return EXIT_FAILED
    name = STATUS_NAMES.get(status, str(status))
    print(f"{args.server} {args.service or '(server)'}: {name}")
    return EXIT_SERVING if status == SERVING else EXIT_NOT_SERVING


def sdk_post(port, path, timeout_s):
    """POSTs {} to the Agones SDK server's REST endpoint; returns None or the error."""
    request = urllib.request.Request(
        f"http://127.0.0.1:{port}{path}",
        data=b"{}",
        headers={"Content-Type": "application/json"},
        method="POST",
    )
    try:
        with urllib.request.urlopen(request, timeout=timeout_s) as response:
            response.read()
        return None
    except (urllib.error.URLError, OSError) as e:
        return str(e)


def run_agones(args):
    if args.sdk_port is None or not 0 < args.sdk_port < 65536:
        raise UsageError("--sdk_port (or $AGONES_SDK_HTTP_PORT) must be a port number")
    ready = False
    start = time.monotonic()
    with open_channel(args) as channel:
        while True:
            status, error = check_once(channel, args.service, args.timeout_s)
            if status == SERVING:
                if not ready:
                    sdk_error = sdk_post(args.sdk_port, "/ready", args.timeout_s)
                    if sdk_error is None:
                        ready = True
                        print("smoke-health: server SERVING, game server Ready", file=sys.stderr)
                    else:
                        print(f"smoke-health: Agones SDK /ready: {sdk_error}", file=sys.stderr)
                if ready:
                    sdk_error = sdk_post(args.sdk_port, "/health", args.timeout_s)
                    if sdk_error is not None:
                        print(f"smoke-health: Agones SDK /health: {sdk_error}", file=sys.stderr)
            else:
                why = error if status is None else STATUS_NAMES.get(status, str(status))
                print(f"smoke-health: {args.server}: {why}; no health ping", file=sys.stderr)
                if not ready and time.monotonic() - start > args.ready_timeout_s:
                    print(
                        f"smoke-health: not SERVING within {args.ready_timeout_s:g} s",
                        file=sys.stderr,
                    )
                    return EXIT_FAILED
            sys.stderr.flush()
            time.sleep(args.period_s)


def positive(text):
    value = float(text)
    if not value > 0:
        raise argparse.ArgumentTypeError(f"must be > 0, got {text}")
    return value


def parse_args(argv):
    env = os.environ.get
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument(
        "--server", default=env("SMOKE_HEALTH_SERVER", "127.0.0.1:50051"), help="host:port"
    )
    common.add_argument(
        "--insecure",
        action="store_true",
        default=env("SMOKE_HEALTH_INSECURE", "") in ("1", "true"),
        help="plaintext (loopback only)",
    )
    common.add_argument(
        "--tls_ca_file", default=env("SMOKE_HEALTH_TLS_CA_FILE", ""), help="PEM roots"
    )
    common.add_argument(
        "--tls_cert_file", default=env("SMOKE_HEALTH_TLS_CERT_FILE", ""), help="PEM client cert"
    )
    common.add_argument(
        "--tls_key_file", default=env("SMOKE_HEALTH_TLS_KEY_FILE", ""), help="its PEM key"
    )
    common.add_argument(
        "--tls_server_name",
        default=env("SMOKE_HEALTH_TLS_SERVER_NAME", ""),
        help="name to check in the server certificate",
    )
    common.add_argument("--service", default="", help="service to ask about (default: the server)")
    common.add_argument("--timeout_s", type=positive, default=3.0, help="deadline of one call")

    parser = argparse.ArgumentParser(
        prog="smoke-health", description=__doc__, formatter_class=argparse.RawTextHelpFormatter
    )
    modes = parser.add_subparsers(dest="mode", required=True)
    modes.add_parser("check", parents=[common], help="one check; exit 0 when SERVING")
    agones = modes.add_parser("agones", parents=[common], help="Agones SDK sidecar loop")
    env_port = os.environ.get("AGONES_SDK_HTTP_PORT")
    agones.add_argument(
        "--sdk_port",
        type=int,
        default=int(env_port) if env_port and env_port.isdigit() else None,
        help="Agones SDK REST port (default: $AGONES_SDK_HTTP_PORT)",
    )
    agones.add_argument("--period_s", type=positive, default=5.0, help="seconds between checks")
    agones.add_argument(
        "--ready_timeout_s", type=positive, default=120.0, help="how long to wait for SERVING"
    )
    return parser.parse_args(argv)


def main(argv):
    args = parse_args(argv)  # argparse exits 2 on a usage error, 0 on --help
    try:
        if args.mode == "check":
            return run_check(args)
        return run_agones(args)
    except UsageError as e:
        print(f"smoke-health: {e}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        return EXIT_FAILED


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
