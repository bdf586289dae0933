#!/usr/bin/env bash
# Builds the codec fuzzers with clang (libFuzzer + AddressSanitizer + UBSan) and runs each one
# for SECONDS seconds (default 20) on the seed corpora that make_fuzz_seeds writes.
#
#   tests/fuzz/run_fuzzers.sh [SECONDS]
#
# Environment: SMOKE_FUZZ_BUILD_DIR (default <repo>/build-fuzz), SMOKE_FUZZ_JOBS (build jobs,
# default nproc), SMOKE_FUZZ_CXX (default clang++; libFuzzer comes with libclang-rt-dev).
# The corpora grow under $SMOKE_FUZZ_BUILD_DIR/corpus and are reused by the next run; a crash
# leaves its input in $SMOKE_FUZZ_BUILD_DIR/artifacts and makes the script exit non-zero
# (reproduce with: <fuzzer> <that file>). Takes about 3 x SECONDS plus the build (about a
# minute on 2 cores the first time, seconds after).
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
seconds=${1:-20}
if ! [[ $seconds =~ ^[0-9]+$ ]] || [[ $seconds -lt 1 ]]; then
  echo "usage: $0 [SECONDS >= 1]" >&2
  exit 2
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
cmake --build "$build" -j "$jobs"

seeds=$build/seeds
rm -rf "$seeds"
"$build/make_fuzz_seeds" "$seeds"
mkdir -p "$build/artifacts"

status=0
for target in grid:grid_decoder particles:particle_decoder frame:frame_decoder; do
  name=${target%%:*}
  fuzzer=$build/${target#*:}_fuzzer
  corpus=$build/corpus/$name
  mkdir -p "$corpus"
  echo "== ${fuzzer##*/}: ${seconds}s"
  # New inputs go to the first directory; the seeds are read only. -timeout: one input may take
  # at most that long; -rss_limit_mb: the decoders' limits keep memory far below it.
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
