#!/usr/bin/env bash
# Builds smoke with a sanitizer and runs its tests there.
#
#   scripts/sanitize.sh asan|tsan [ctest arguments...]
#
#   asan  AddressSanitizer + LeakSanitizer + UndefinedBehaviorSanitizer (UB aborts the test) in
#         <repo>/build-asan; runs every test unless ctest arguments narrow it.
#   tsan  ThreadSanitizer in <repo>/build-tsan; builds and runs only the suites labelled server,
#         client, persistence and stress (where threads meet), and tsan (the check of what
#         follows). Debian's Abseil is not built with TSan: every binary links
#         tests/sanitizers/tsan_absl_annotations.cc first, which announces each absl::Mutex /
#         CondVar / Notification operation to TSan (also those of gRPC, whose locks are
#         absl::Mutex), so a report is a race to fix. scripts/test.sh runs it after the ASan
#         stage; tests/sanitizers/README.md says what TSan still cannot see.
#
# Extra arguments go to ctest, e.g. `scripts/sanitize.sh asan -R Codec` or `-E Stability`.
# The build uses -O1 -g1 with assertions on: a checking build, not a fast one.
#
# Environment:
#   SMOKE_SANITIZE_BUILD_DIR  build folder (default <repo>/build-asan or <repo>/build-tsan)
#   SMOKE_SANITIZE_JOBS       build and ctest jobs (default nproc); the build runs under nice
#   SMOKE_SANITIZE_TARGETS    space-separated targets to build instead of the default set
#
# The sanitizer options and the suppression files (each entry with its reason) come from
# tests/sanitizers/; see tests/sanitizers/README.md. Exit status: ctest's (non-zero when a test
# fails or a sanitizer reports), 2 for a usage error.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)

usage() {
  sed -n '2,/^set -euo/p' "$0" | sed '$d' | sed 's/^# \{0,1\}//'
}
if [[ $# -lt 1 ]]; then
  usage >&2
  exit 2
fi
kind=$1
shift
case $kind in
  -h | --help)
    usage
    exit 0
    ;;
  asan)
    sanitize=address,undefined
    default_build=$root/build-asan
    ctest_filter=()
    ;;
  tsan)
    sanitize=thread
    default_build=$root/build-tsan
    # The suites where threads meet: the server, its persistence and stress tests, the client;
    # and the check of the Abseil annotations themselves (tsan_absl_annotations_test).
    ctest_filter=(-L '^(server|client|persistence|stress|tsan)$')
    ;;
  *)
    echo "sanitize.sh: unknown sanitizer '$kind' (expected asan or tsan)" >&2
    usage >&2
    exit 2
    ;;
esac

build=${SMOKE_SANITIZE_BUILD_DIR:-$default_build}
jobs=${SMOKE_SANITIZE_JOBS:-$(nproc)}
"$root/scripts/install-deps.sh"
supp=$root/tests/sanitizers
# Set before the build too: test discovery runs the instrumented test binaries. halt_on_error:
# a report fails the test instead of scrolling by; GCC's runtimes symbolize the stacks.
# ignore_noninstrumented_modules: what the uninstrumented Debian libraries (gRPC, protobuf,
# Abseil) do through intercepted calls (malloc, free, memcpy, sendmsg) is not recorded, as their
# own loads and stores are not: TSan would pair them with invisible lock-free handoffs inside
# gRPC and report races there. Races between accesses of instrumented code are all reported.
export ASAN_OPTIONS="detect_leaks=1:detect_stack_use_after_return=1:check_initialization_order=1:strict_init_order=1:halt_on_error=1${ASAN_OPTIONS:+:$ASAN_OPTIONS}"
export LSAN_OPTIONS="suppressions=$supp/lsan.supp:print_suppressions=0${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:suppressions=$supp/ubsan.supp${UBSAN_OPTIONS:+:$UBSAN_OPTIONS}"
export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:ignore_noninstrumented_modules=1:suppressions=$supp/tsan.supp${TSAN_OPTIONS:+:$TSAN_OPTIONS}"

start=$SECONDS
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1" -DSMOKE_SANITIZE="$sanitize" \
  -DSMOKE_BUILD_BENCH=OFF >/dev/null
if [[ -n ${SMOKE_SANITIZE_TARGETS:-} ]]; then
  read -r -a targets <<<"$SMOKE_SANITIZE_TARGETS"
elif [[ $kind == asan ]]; then
  targets=(all)  # every test and binary (the benchmarks are off)
else
  # The test binaries of those suites and the binaries their scripts start.
  mapfile -t targets < <(cmake --build "$build" --target help |
    sed -n 's/^\([A-Za-z0-9_.-]*\): phony$/\1/p' |
    grep -E '^(smoke_server_test|persistence_test|stress_test|scenario_cli_test|.*client.*_test|tsan_absl_annotations_test|smoke-server|smoke-client|smoke-scenario|smoke_python_stubs)$' || true)
fi
echo "sanitize.sh: $kind build in $build (targets: ${targets[*]})" >&2
nice -n 10 cmake --build "$build" -j "$jobs" --target "${targets[@]}"
echo "sanitize.sh: $kind build took $((SECONDS - start)) s" >&2

start=$SECONDS
status=0
ctest --test-dir "$build" --output-on-failure -j "$jobs" "${ctest_filter[@]}" "$@" || status=$?
echo "sanitize.sh: $kind tests took $((SECONDS - start)) s (ctest exit $status)" >&2
exit "$status"
