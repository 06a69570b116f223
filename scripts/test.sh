#!/usr/bin/env bash
# README command 2: install dependencies, build, run the whole test suite (ctest).
#   bash scripts/test.sh              normal build in build/
#   bash scripts/test.sh --sanitize   ASan + UBSan build in build-asan/ (CI runs both)
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/deps.sh
if [ "${1:-}" = "--sanitize" ]; then
  bash scripts/build.sh build-asan -DDYN_SANITIZE=ON -DDYN_BENCHMARKS=OFF
  export ASAN_OPTIONS=detect_leaks=1:abort_on_error=0
  export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
  ctest --test-dir build-asan --output-on-failure -j 2 -E "${DYN_SANITIZE_EXCLUDE:-^$}"
else
  bash scripts/build.sh build
  ctest --test-dir build --output-on-failure -j 2
fi
