#!/usr/bin/env bash
# README command 2: install dependencies, build, run the whole test suite (ctest).
#   bash scripts/test.sh              normal build in build/, every test
#   bash scripts/test.sh --fast       normal build in build/, only the tests labelled fast
#   bash scripts/test.sh --sanitize   ASan + UBSan build in build-asan/ (CI runs both)
#   bash scripts/test.sh --tsan       ThreadSanitizer build in build-tsan/, thread test only
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/deps.sh
if [ "${1:-}" = "--sanitize" ]; then
  bash scripts/build.sh build-asan -DDYN_SANITIZE=ON -DDYN_BENCHMARKS=OFF
  export ASAN_OPTIONS=detect_leaks=1:abort_on_error=0
  export LSAN_OPTIONS="suppressions=$PWD/tests/lsan.supp:print_suppressions=0"
  export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
  # the slow optimizer searches (label slow) are left out: ~3x slower under ASan, and the same
  # code runs in the fast optimizer tests
  ctest --test-dir build-asan --output-on-failure -j 2 \
    -E "${DYN_SANITIZE_EXCLUDE:-regression/optimize_heldout_test}"
elif [ "${1:-}" = "--tsan" ]; then
  # only the concurrency test (STYLE T10); Simbody itself is not instrumented
  bash scripts/build.sh build-tsan -DDYN_TSAN=ON -DDYN_BENCHMARKS=OFF --target unit_thread_test
  export TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1
  ctest --test-dir build-tsan --output-on-failure -R '^unit/thread_test$'
elif [ "${1:-}" = "--fast" ]; then
  bash scripts/build.sh build
  ctest --test-dir build --output-on-failure -j 2 -L fast
else
  bash scripts/build.sh build
  ctest --test-dir build --output-on-failure -j 2
fi
