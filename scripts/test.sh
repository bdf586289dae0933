#!/usr/bin/env bash
# The README's test command: installs what is missing, builds everything and runs every test,
# then the libFuzzer run of the decoders, then the whole suite again under AddressSanitizer +
# UndefinedBehaviorSanitizer in build-asan (scripts/sanitize.sh; tests/sanitizers/README.md).
#
# Environment:
#   SMOKE_BUILD_DIR          the normal build (default <repo>/build)
#   SMOKE_FUZZ_SECONDS       seconds per fuzzer (default 20)
#   SMOKE_SKIP_SANITIZERS=1  skip the ASan + UBSan stage (CI never sets it; for quick local runs)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build_dir=${SMOKE_BUILD_DIR:-$root/build}

stage_start=$SECONDS
"$root/scripts/build.sh"
ctest --test-dir "$build_dir" --output-on-failure -j "$(nproc)"
echo "test.sh: build and tests took $((SECONDS - stage_start)) s" >&2

# A short libFuzzer run of every decoder (clang with ASan and UBSan); see docs/codec.md.
stage_start=$SECONDS
"$root/scripts/install-deps.sh" clang libclang-rt-14-dev
"$root/tests/fuzz/run_fuzzers.sh" "${SMOKE_FUZZ_SECONDS:-20}"
echo "test.sh: fuzzers took $((SECONDS - stage_start)) s" >&2

if [[ ${SMOKE_SKIP_SANITIZERS:-0} == 1 ]]; then
  echo "test.sh: SMOKE_SKIP_SANITIZERS=1: skipping the ASan + UBSan suite" >&2
  exit 0
fi
# Every test under ASan + UBSan, except the ones listed in tests/sanitizers/asan-exclude.txt
# (each with its reason: long runs whose code the shorter tests already cover).
stage_start=$SECONDS
exclude=$(grep -v '^[[:space:]]*\(#\|$\)' "$root/tests/sanitizers/asan-exclude.txt" | paste -sd '|')
# The binaries of the suites verified under ASan so far (see asan-exclude.txt).
SMOKE_SANITIZE_TARGETS=${SMOKE_SANITIZE_TARGETS:-"smoke-server smoke-sim physics_test codec_test scenario_test report_test tools_test sim_test gpu_test smoke_server_test"} \
  "$root/scripts/sanitize.sh" asan ${exclude:+-E "$exclude"}
echo "test.sh: ASan + UBSan stage took $((SECONDS - stage_start)) s" >&2
