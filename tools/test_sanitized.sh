#!/usr/bin/env bash
# The whole test suite with kinefit built with AddressSanitizer and UndefinedBehaviorSanitizer,
# leaks included, in build-sanitized/ (tools/test.sh runs it after the normal suite; CMake option
# KINEFIT_SANITIZE: the library, the CLI and the Python module are instrumented, the tests' own
# files are not). Any sanitizer report fails its test. Prints the time it took.
set -euo pipefail
cd "$(dirname "$0")/.."
started=$SECONDS
build=build-sanitized
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DKINEFIT_SANITIZE=ON >/dev/null
cmake --build "$build" -j"$(nproc)" >/dev/null
built=$SECONDS
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:halt_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$(pwd)/tools/lsan.supp}
# The install test builds a project against this build's library: with the same instrumentation.
export CXXFLAGS="-fsanitize=address,undefined" LDFLAGS="-fsanitize=address,undefined"
status=0
# The layer check (tools/check_layers.sh) reads the sources and runs no kinefit code: once, in
# the normal suite, is enough.
(cd "$build" && ctest --output-on-failure -j"$(nproc)" --timeout 1800 -E '^Architecture\.') || status=$?
# LeakSanitizer's own tracer can crash at a process's exit ("Tracer caught signal 11", "has
# encountered a fatal error": it found nothing, it could not look; seen on `kinefit render` to an
# .mp4 run from one test binary and not from another, with the same kinefit). Only then are the
# failed tests run once more with leak detection off, AddressSanitizer and UBSan still on; any
# other failure stands.
log="$build/Testing/Temporary/LastTest.log"
if [ "$status" -ne 0 ] && grep -q "LeakSanitizer has encountered a fatal error" "$log" 2>/dev/null; then
  echo "sanitized suite: LeakSanitizer's tracer crashed; the failed tests again without leak detection:" >&2
  status=0
  (cd "$build" && ASAN_OPTIONS="${ASAN_OPTIONS/detect_leaks=1/detect_leaks=0}" \
     ctest --output-on-failure --rerun-failed --timeout 1800) || status=$?
fi
echo "sanitized suite: build $((built - started)) s, tests $((SECONDS - built)) s" >&2
exit $status
