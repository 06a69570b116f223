#!/usr/bin/env bash
# Configure and build into build/ (or $1 with extra cmake args after it). Used by test.sh and
# kick_lab.sh; the CLI ends up at <builddir>/bin/dynsim.
set -euo pipefail
cd "$(dirname "$0")/.."
bdir="${1:-build}"; shift || true
cmake -S . -B "$bdir" -DCMAKE_BUILD_TYPE=RelWithDebInfo "$@" > "$bdir.cmake.log" 2>&1 || { cat "$bdir.cmake.log"; exit 1; }
cmake --build "$bdir" -j "$(nproc)"
