#!/usr/bin/env bash
# The README's demo command: installs what is missing, builds, runs the closed-room scenario
# offline with smoke-sim and writes its tables and plot to out/closed-room/.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build_dir=${SMOKE_BUILD_DIR:-$root/build}
duration_s=${SMOKE_DEMO_DURATION_S:-120}
out_dir=${SMOKE_DEMO_OUT:-$root/out/closed-room}
"$root/scripts/build.sh"
"$build_dir/server/tools/smoke-sim" \
  --scenario "$root/scenarios/closed-room.textproto" \
  --duration_s "$duration_s" \
  --out "$out_dir"
echo "demo: tables and plot in $out_dir (layer.csv, profile.csv, profile.png)"
