#!/usr/bin/env bash
# Fuzz every reader, and the paths past them, with libFuzzer (+ ASan/UBSan) for a bounded time
# and fail on any crash, leak, sanitizer report or timeout.
#   bash scripts/fuzz.sh                 all targets: jnt msl mot ktx params model run
#                                        (model: a .jnt/.msl pair assembled and run for 10 ms;
#                                        run: a params file run against the kick model)
#   bash scripts/fuzz.sh mot ktx         only these
#   FUZZ_SECONDS=300 bash scripts/fuzz.sh   time per target (default 60)
# Build: clang, -DDYN_FUZZ=ON, in build-fuzz/ (FUZZ_BUILD_DIR overrides). Seeds come from
# tests/fuzz/corpus/<format>/; the growing corpus is build-fuzz/corpus/<format>/ and crash
# inputs are saved as build-fuzz/artifacts/<format>-crash-*.
set -euo pipefail
cd "$(dirname "$0")/.."
bdir="${FUZZ_BUILD_DIR:-build-fuzz}"
secs="${FUZZ_SECONDS:-60}"
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(jnt msl mot ktx params model run)

cmake -S . -B "$bdir" -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DDYN_FUZZ=ON \
  -DDYN_BENCHMARKS=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo >"$bdir.cmake.log" 2>&1 ||
  { cat "$bdir.cmake.log"; exit 1; }
cmake --build "$bdir" -j 2 --target $(printf 'fuzz_%s ' "${targets[@]}")

mkdir -p "$bdir/artifacts"
failed=()
for t in "${targets[@]}"; do
  mkdir -p "$bdir/corpus/$t"
  echo "== fuzz_$t for ${secs}s"
  maxlen=8192
  [ "$t" = model ] && maxlen=32768 # the kick .jnt + .msl seed is 17 kB
  if ! UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 "$bdir/fuzz/fuzz_$t" \
      -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 -max_len="$maxlen" \
      -artifact_prefix="$bdir/artifacts/$t-" -print_final_stats=1 \
      "$bdir/corpus/$t" "tests/fuzz/corpus/$t" >"$bdir/fuzz_$t.log" 2>&1; then
    failed+=("$t")
    tail -40 "$bdir/fuzz_$t.log"
  else
    grep -E '^stat::number_of_executed_units|^Done' "$bdir/fuzz_$t.log" | tr '\n' ' '; echo
  fi
done
if [ ${#failed[@]} -ne 0 ]; then
  echo "fuzz.sh: crashes in: ${failed[*]} (inputs in $bdir/artifacts/)"
  exit 1
fi
echo "fuzz.sh: no crash in ${targets[*]} (${secs}s each)"
