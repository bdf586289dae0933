#!/usr/bin/env bash
# Builds the fuzzers with clang (libFuzzer + AddressSanitizer + UBSan) and runs each one for
# SECONDS seconds (default 20) on its seed corpus: the codec decoders (grid, particles, frame),
# the scenario loader and validator (scenario), a room's mesh import (mesh) and the service's
# request handling (request).
#
#   tests/fuzz/run_fuzzers.sh [SECONDS] [NAME...]     NAME: grid particles frame scenario mesh
#                                                            request
#
# Environment: SMOKE_FUZZ_BUILD_DIR (default <repo>/build-fuzz), SMOKE_FUZZ_JOBS (build jobs,
# default nproc), SMOKE_FUZZ_CXX (default clang++; libFuzzer comes with libclang-rt-dev).
# Seeds: make_fuzz_seeds writes real encodings; the scenario corpus also gets scenarios/*.textproto
# and the small hand-written files in tests/fuzz/seeds/scenario/ (broken ones among them); the
# mesh corpus the files in tests/fuzz/seeds/mesh/ and scenarios/*.obj (each input's first byte
# picks the format: mesh_import_fuzzer.cc); the request corpus the inputs in
# tests/fuzz/seeds/request/ that once found a bug.
# The corpora grow under $SMOKE_FUZZ_BUILD_DIR/corpus and are reused by the next run; a crash
# leaves its input in $SMOKE_FUZZ_BUILD_DIR/artifacts and makes the script exit non-zero
# (reproduce with: <fuzzer> <that file>). Takes about 6 x SECONDS plus the build (several
# minutes on 2 cores the first time: the simulation and the service are built instrumented;
# seconds after). Longer runs: docs/reliability.md.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
seconds=${1:-20}
if ! [[ $seconds =~ ^[0-9]+$ ]] || [[ $seconds -lt 1 ]]; then
  echo "usage: $0 [SECONDS >= 1] [grid|particles|frame|scenario|mesh|request ...]" >&2
  exit 2
fi
shift || true
all=(grid:grid_decoder particles:particle_decoder frame:frame_decoder scenario:scenario
     mesh:mesh_import request:request)
targets=()
if [[ $# -eq 0 ]]; then
  targets=("${all[@]}")
else
  for name in "$@"; do
    found=
    for t in "${all[@]}"; do
      if [[ ${t%%:*} == "$name" ]]; then targets+=("$t"); found=1; fi
    done
    if [[ -z $found ]]; then
      echo "run_fuzzers: unknown fuzzer \"$name\" (grid, particles, frame, scenario, mesh," \
        "request)" >&2
      exit 2
    fi
  done
fi
build=${SMOKE_FUZZ_BUILD_DIR:-$root/build-fuzz}
jobs=${SMOKE_FUZZ_JOBS:-$(nproc)}
cxx=${SMOKE_FUZZ_CXX:-clang++}
if ! command -v "$cxx" >/dev/null; then
  echo "run_fuzzers: $cxx not found (install clang and libclang-rt-dev)" >&2
  exit 1
fi

generator=()
if command -v ninja >/dev/null; then generator=(-G Ninja); fi
cmake -S "$root/tests/fuzz" -B "$build" "${generator[@]}" -DCMAKE_CXX_COMPILER="$cxx" \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
fuzzers=(make_fuzz_seeds)
for t in "${targets[@]}"; do fuzzers+=("${t#*:}_fuzzer"); done
cmake --build "$build" -j "$jobs" --target "${fuzzers[@]}"

seeds=$build/seeds
rm -rf "$seeds"
"$build/make_fuzz_seeds" "$seeds" "$root"/scenarios/*.textproto
cp "$root"/scenarios/*.textproto "$root"/tests/fuzz/seeds/scenario/*.textproto "$seeds/scenario/"
# Mesh files, each behind the byte that picks its format ("o": obj).
mkdir -p "$seeds/mesh"
cp "$root"/tests/fuzz/seeds/mesh/* "$seeds/mesh/"
for obj in "$root"/scenarios/*.obj; do
  { printf 'o\n'; cat "$obj"; } >"$seeds/mesh/$(basename "$obj")"
done
# Inputs that once crashed a fuzzer, kept as regression seeds (tests/fuzz/seeds/request/).
mkdir -p "$seeds/request"
cp "$root"/tests/fuzz/seeds/request/* "$seeds/request/"
mkdir -p "$build/artifacts"

status=0
for target in "${targets[@]}"; do
  name=${target%%:*}
  fuzzer=$build/${target#*:}_fuzzer
  corpus=$build/corpus/$name
  mkdir -p "$corpus"
  echo "== ${fuzzer##*/}: ${seconds}s"
  # New inputs go to the first directory; the seeds are read only. -timeout: one input may take
  # at most that long; -rss_limit_mb: the decoders' and the fuzzers' limits keep memory far
  # below it.
  if ! ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
      "$fuzzer" "$corpus" "$seeds/$name" -max_total_time="$seconds" -timeout=10 \
      -rss_limit_mb=2048 -max_len=65536 -print_final_stats=1 \
      -artifact_prefix="$build/artifacts/$name-" 2>"$build/$name.log"; then
    echo "run_fuzzers: ${fuzzer##*/} failed; see $build/$name.log and $build/artifacts/" >&2
    tail -n 40 "$build/$name.log" >&2
    status=1
  else
    grep -E "^stat::(number_of_executed_units|new_units_added)|Done [0-9]+ runs" "$build/$name.log" || true
  fi
done
exit $status
