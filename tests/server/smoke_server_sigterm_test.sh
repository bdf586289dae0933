#!/usr/bin/env bash
# smoke-server as a process: --help documents the flags, it refuses plaintext on a public
# address, prints where it listens, and exits 0 after SIGTERM with "stopped" in its log; a FIFO
# named like a state file is moved aside, not opened (it used to hang the start-up).
set -euo pipefail
server="$1"
help=$("$server" --help 2>&1 || true)
grep -q -- "--insecure" <<<"$help" || { echo "--help does not list --insecure"; exit 1; }
if "$server" --insecure --listen 0.0.0.0:0 2>/dev/null; then echo "plaintext on 0.0.0.0 accepted"; exit 1; fi
log=$(mktemp)
out=$(mktemp)
state=$(mktemp -d)
trap 'rm -f "$log" "$out"; rm -rf "$state"' EXIT
mkfifo "$state/room-stuck.smokestate"
"$server" --insecure --listen 127.0.0.1:0 --metrics_port 0 --state_dir "$state" >"$out" 2>"$log" &
pid=$!
for _ in $(seq 100); do grep -q "listening on 127.0.0.1:" "$out" && break; sleep 0.1; done
grep -q "smoke-server listening on 127.0.0.1:" "$out" || { echo "no listening line"; cat "$out" "$log"; exit 1; }
kill -TERM "$pid"
wait "$pid"
grep -q "stopped" "$log" || { echo "no graceful stop"; cat "$log"; exit 1; }
grep -q "not a regular file (a FIFO)" "$log" || { echo "the FIFO is not reported"; cat "$log"; exit 1; }
[[ -p "$state/room-stuck.smokestate.corrupt" ]] || { echo "the FIFO is not moved aside"; exit 1; }
echo "ok"
