#!/usr/bin/env bash
# The whole test suite. First the Release build and every ctest test (labels
# unit, golden, bad, realdata); then, unless SPLITGRAM_QUICK=1, the asan preset (clang,
# AddressSanitizer + UndefinedBehaviorSanitizer) running the same tests (but the two
# whole-library gates) and the
# fuzz targets for FUZZ_SECONDS each, and the tsan preset running the unit
# tests (among them Concurrency.ManyLotsOnAllThreadsMatchOneThread) under
# ThreadSanitizer.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
ctest --test-dir build --output-on-failure -j2
if [ "${SPLITGRAM_QUICK:-0}" = 1 ]; then
  exit 0
fi
cmake --preset asan
cmake --build --preset asan
# The two whole-library gates (every shared model extracted, derived and
# compared; every model widened) run in the Release stage above; under ASan
# they would take twelve minutes, and each model's round trip, which runs the
# same extractor code, is a test of its own here (roundtrip/flightgear/...).
ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 ctest --test-dir build-asan --output-on-failure -j2 \
  -E '^roundtrip/(library_gate|resize_wider)$'
bash tests/fuzz/run.sh build-asan "${FUZZ_SECONDS:-60}"
cmake --preset tsan
cmake --build --preset tsan --target sg_unit_tests splitgram
TSAN_OPTIONS=halt_on_error=1 ctest --test-dir build-tsan -L unit -E "^fuzz/" --output-on-failure -j2
