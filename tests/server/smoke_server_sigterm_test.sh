#!/usr/bin/env bash
# smoke-server as a process: --help documents the flags, it refuses plaintext on a public
# address, prints where it listens, and exits 0 after SIGTERM with "stopped" in its log.
set -euo pipefail
server="$1"
help=$("$server" --help 2>&1 || true)
grep -q -- "--insecure" <<<"$help" || { echo "--help does not list --insecure"; exit 1; }
if "$server" --insecure --listen 0.0.0.0:0 2>/dev/null; then echo "plaintext on 0.0.0.0 accepted"; exit 1; fi
log=$(mktemp)
out=$(mktemp)
trap 'rm -f "$log" "$out"' EXIT
"$server" --insecure --listen 127.0.0.1:0 --metrics_port 0 >"$out" 2>"$log" &
pid=$!
for _ in $(seq 100); do grep -q "listening on 127.0.0.1:" "$out" && break; sleep 0.1; done
grep -q "smoke-server listening on 127.0.0.1:" "$out" || { echo "no listening line"; cat "$out" "$log"; exit 1; }
kill -TERM "$pid"
wait "$pid"
grep -q "stopped" "$log" || { echo "no graceful stop"; cat "$log"; exit 1; }
echo "ok"
