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
# issue 12's reference: MuJoCo RK4 at 1 ms on the equivalent leg, timed in the same process as
# dynsim's kick; built only when CMake found libmujoco-dev
if [ -x build/benchmarks/mujoco_kick ]; then
  DYN_MACHINE="$machine" build/benchmarks/mujoco_kick 9 > "benchmarks/results/$machine/mujoco_kick.csv"
  cat "benchmarks/results/$machine/mujoco_kick.csv"
else
  echo "bench.sh: build/benchmarks/mujoco_kick not built (no libmujoco-dev): MuJoCo side-by-side skipped"
fi
# the held-out excitation search (issue 11): 50 random kicks, ~30-60 min on 2 cores; only with
# DYN_BENCH_OPTIMIZE=1
if [ "${DYN_BENCH_OPTIMIZE:-0}" = 1 ]; then
  build/benchmarks/optimize_heldout_bench 50 0 0 "benchmarks/results/$machine/optimize_heldout.csv" \
    | tee "benchmarks/results/$machine/optimize_heldout_summary.txt"
fi
