#!/usr/bin/env bash
# The README's test command: installs what is missing, builds everything and runs every test.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build_dir=${SMOKE_BUILD_DIR:-$root/build}
"$root/scripts/build.sh"
ctest --test-dir "$build_dir" --output-on-failure -j "$(nproc)"
# A short libFuzzer run of every decoder (clang with ASan and UBSan); see docs/codec.md.
"$root/scripts/install-deps.sh" clang libclang-rt-14-dev
"$root/tests/fuzz/run_fuzzers.sh" "${SMOKE_FUZZ_SECONDS:-20}"
