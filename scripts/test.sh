#!/usr/bin/env bash
# The README's test command: installs what is missing, builds everything and runs every test,
# then the libFuzzer run of the decoders, then the whole suite again under AddressSanitizer +
# UndefinedBehaviorSanitizer in build-asan, then the server, client, persistence and stress
# suites under ThreadSanitizer in build-tsan (scripts/sanitize.sh; tests/sanitizers/README.md).
#
# Environment:
#   SMOKE_BUILD_DIR          the normal build (default <repo>/build)
#   SMOKE_FUZZ_SECONDS       seconds per fuzzer (default 20)
#   SMOKE_SKIP_SANITIZERS=1  skip the ASan + UBSan and TSan stages (CI never sets it; for quick
#                            local runs)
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
  echo "test.sh: SMOKE_SKIP_SANITIZERS=1: skipping the ASan + UBSan and TSan suites" >&2
  exit 0
fi
# Every test under ASan + UBSan, except the ones listed in tests/sanitizers/asan-exclude.txt
# (each with its reason: wall-clock tests whose logic other tests cover under ASan).
stage_start=$SECONDS
exclude=$(grep -v '^[[:space:]]*\(#\|$\)' "$root/tests/sanitizers/asan-exclude.txt" | paste -sd '|')
# Every test binary, the binaries the tests start and the Python stubs (tests/*/CMakeLists.txt);
# the benchmarks and fuzzers are not needed. A test binary missing here shows as a failing
# <target>_NOT_BUILT test.
SMOKE_SANITIZE_TARGETS=${SMOKE_SANITIZE_TARGETS:-"smoke-server smoke-sim smoke-client smoke-scenario smoke_client_example smoke_python_stubs codec_test e2e_test gpu_test persistence_test physics_test render_test report_test scenario_cli_test scenario_test sim_test smoke_client_test smoke_server_test stress_test tools_test smoke_client_c smoke_client_c_test"} \
  "$root/scripts/sanitize.sh" asan ${exclude:+-E "$exclude"}
echo "test.sh: ASan + UBSan stage took $((SECONDS - stage_start)) s" >&2

# The suites where threads meet (labels server, client, persistence, stress) under TSan, built
# with only their binaries (sanitize.sh's tsan default; SMOKE_SANITIZE_TARGETS is the ASan
# stage's). Abseil's and gRPC's locks are visible to it through tests/sanitizers/
# tsan_absl_annotations.cc, so any report fails the stage.
# Less the tests in tsan-exclude.txt (wall-clock assertions, each with its reason).
stage_start=$SECONDS
exclude=$(grep -v '^[[:space:]]*\(#\|$\)' "$root/tests/sanitizers/tsan-exclude.txt" | paste -sd '|')
SMOKE_SANITIZE_TARGETS= "$root/scripts/sanitize.sh" tsan ${exclude:+-E "$exclude"}
echo "test.sh: TSan stage took $((SECONDS - stage_start)) s" >&2
