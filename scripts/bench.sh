#!/usr/bin/env bash
# Run the benchmarks (never part of ctest) and store their CSV under
# benchmarks/results/<machine>/ (STYLE P2). Usage: bash scripts/bench.sh [machine-name]
set -euo pipefail
cd "$(dirname "$0")/.."
machine="${1:-$(uname -n | tr -c 'A-Za-z0-9_.\n-' '_')}"
bash scripts/build.sh build
mkdir -p "benchmarks/results/$machine"
DYN_MACHINE="$machine" build/benchmarks/kick_bench 10 1e-6 > "benchmarks/results/$machine/kick_1s.csv"
DYN_MACHINE="$machine" build/benchmarks/kick_bench 10 1e-8 | tail -n +2 >> "benchmarks/results/$machine/kick_1s.csv"
cat "benchmarks/results/$machine/kick_1s.csv"
