#!/usr/bin/env bash
# Configure and build into build/ (or $1 with extra cmake args after it). Used by test.sh and
# kick_lab.sh; the CLI ends up at <builddir>/bin/dynsim.
set -euo pipefail
cd "$(dirname "$0")/.."
bdir="${1:-build}"; shift || true
# arguments: cmake -D options, then optionally --target NAME (build only that target)
cfg=(); tgt=()
while [ $# -gt 0 ]; do
  if [ "$1" = "--target" ]; then tgt=(--target "$2"); shift 2; else cfg+=("$1"); shift; fi
done
cmake -S . -B "$bdir" -DCMAKE_BUILD_TYPE=RelWithDebInfo "${cfg[@]}" > "$bdir.cmake.log" 2>&1 || { cat "$bdir.cmake.log"; exit 1; }
cmake --build "$bdir" -j "$(nproc)" "${tgt[@]}"
