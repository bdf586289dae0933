#!/usr/bin/env bash
# The README's demo command: installs what is missing, builds, starts smoke-server on a loopback
# port, plays the closed-room scenario on it (smoke-scenario prints the layer height and
# visibility table as the room fills), renders PNG frames of the room through the client
# (smoke-client render), and stops the server. Everything lands in out/demo/.
#
#   SMOKE_DEMO_DURATION_S  simulated seconds to play (default 60)
#   SMOKE_DEMO_TIME_SCALE  simulated seconds per wall second (default 4)
#   SMOKE_DEMO_OUT         output folder (default out/demo)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build_dir=${SMOKE_BUILD_DIR:-$root/build}
duration_s=${SMOKE_DEMO_DURATION_S:-60}
time_scale=${SMOKE_DEMO_TIME_SCALE:-4}
out_dir=${SMOKE_DEMO_OUT:-$root/out/demo}
scenario="$root/scenarios/closed-room.textproto"

"$root/scripts/build.sh"
mkdir -p "$out_dir/frames"
rm -f "$out_dir"/frames/*.png

echo "demo: starting smoke-server (loopback, plaintext)"
"$build_dir/server/service/smoke-server" --insecure --listen 127.0.0.1:0 --metrics_port -1 \
  >"$out_dir/server.out" 2>"$out_dir/server.log" &
server_pid=$!
render_pid=
cleanup() {
  [[ -n "$render_pid" ]] && kill "$render_pid" 2>/dev/null || true
  kill -TERM "$server_pid" 2>/dev/null || true
  wait "$server_pid" 2>/dev/null || true
}
trap cleanup EXIT
port=
for _ in $(seq 300); do
  port=$(sed -n 's/.*listening on 127\.0\.0\.1:\([0-9]*\).*/\1/p' "$out_dir/server.out" | head -1)
  [[ -n "$port" ]] && break
  kill -0 "$server_pid" 2>/dev/null || { cat "$out_dir/server.log" >&2; exit 1; }
  sleep 0.1
done
[[ -n "$port" ]] || { echo "demo: smoke-server did not start" >&2; cat "$out_dir/server.log" >&2; exit 1; }
server="127.0.0.1:$port"
echo "demo: smoke-server on $server; playing $scenario for $duration_s simulated s at ${time_scale}x"

# The renderer subscribes once the room exists and writes a frame every 10 simulated seconds.
(
  for _ in $(seq 100); do
    "$build_dir/client/tools/smoke-client" render demo --server "$server" --insecure \
      --out_dir "$out_dir/frames" --every 100 --frames $((duration_s / 10)) \
      --duration_s $((duration_s / time_scale + 30)) \
      >"$out_dir/render.log" 2>&1 && exit 0
    grep -q "NOT_FOUND" "$out_dir/render.log" || exit 1
    sleep 0.2
  done
) &
render_pid=$!

"$build_dir/client/tools/smoke-scenario" run "$scenario" --server "$server" --insecure \
  --room demo --server_side --time_scale "$time_scale" --duration_s "$duration_s" --delete

wait "$render_pid" || echo "demo: the renderer failed, see $out_dir/render.log" >&2
render_pid=
frames=$(ls "$out_dir"/frames/*.png 2>/dev/null | wc -l)
echo "demo: $frames rendered frames in $out_dir/frames/, server log in $out_dir/server.log"
