#!/usr/bin/env bash
# sensitivity.sh -- CLI test of 'dynsim sensitivity' (STYLE T9): usage errors, the table's
# shape, determinism with a seed, the CSV output, and the nominal row equal to what 'dynsim run'
# writes for the same params. (The numbers themselves: tests/unit/sensitivity_test.c.)
# Usage: bash tests/cli/sensitivity.sh path/to/dynsim (run from the repo root, as ctest does).
set -u
cli="$1"
fails=0
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
P=data/params_inverse.txt
run() { "$cli" sensitivity "$@" >"$tmp/out" 2>"$tmp/err"; rc=$?; }
expect_err() {
  local code="$1" err="$2"
  shift 2
  run "$@"
  [ "$rc" = "$code" ] || fail "sensitivity $*: exit $rc, expected $code"
  [ "$(cat "$tmp/err")" = "$err" ] || fail "sensitivity $*: stderr '$(cat "$tmp/err")', expected '$err'"
}

run --help
[ "$rc" = 0 ] || fail "--help exit $rc"
grep -q 'offsets +-2 deg per gencoord' "$tmp/out" || fail "--help: standard sweep"
expect_err 1 "dynsim: sensitivity: expected a params file (see dynsim sensitivity --help)"
expect_err 1 "dynsim: sensitivity: --offset expects GENCOORD=DEG, found '2'" $P --offset 2
expect_err 1 "dynsim: sensitivity: --offset expects a number, found 'x'" $P --offset hip_flexion=x
expect_err 1 "dynsim: sensitivity: unknown gencoord 'ankle' (the model has hip_flexion, knee_flexion)" $P --offset ankle=1
expect_err 1 "dynsim: sensitivity: --noise expects a sd > 0 (degrees), found '0'" $P --noise 0
expect_err 1 "dynsim: sensitivity: --cutoff expects a number > 0, found '-3'" $P --cutoff -3
expect_err 1 "dynsim: sensitivity: --trials expects an integer 1..100000, found '0'" $P --trials 0
expect_err 1 "dynsim: sensitivity: --seed expects a non-negative integer, found '-1'" $P --seed -1
expect_err 1 "dynsim: sensitivity: unknown or incomplete option '--bogus' (see dynsim sensitivity --help)" $P --bogus
expect_err 2 "dynsim: tests/io/bad/run_nan.ktx:8: frame 3, value 3 (element \"knee_flexion_gcv_10\"): expected a finite number, found \"nan\"" \
  tests/io/bad/run_nan.txt --cutoff 8
# a muscle file in an inverse run, and a kinetics file that prescribes one of two gencoords: each
# error names the line that causes it (the params file's muscle_file line, the .mot's names line)
expect_err 2 "dynsim: tests/io/bad/run_inv_muscles.txt:5: inverse dynamics with a muscle file is not supported; remove muscle_file (the torques are then the net joint moments)" \
  tests/io/bad/run_inv_muscles.txt --cutoff 8
expect_err 2 "dynsim: tests/io/bad/run_partial.mot:5: sensitivity needs position data for every gencoord; \"knee_flexion\" has none usable (the run would not be inverse dynamics)" \
  tests/io/bad/run_partial.txt --cutoff 8
# a forward params file is not an inverse-dynamics run
run data/params.txt --cutoff 8
[ "$rc" = 2 ] || fail "forward params: exit $rc"

# a chosen set of cases: one row per case and gencoord, the nominal first
run $P --offset hip_flexion=1 --noise 0.5 --trials 5 --seed 7 --cutoff 8 --time-scale 1.1 --csv "$tmp/s.csv"
[ "$rc" = 0 ] || fail "cases: exit $rc ($(cat "$tmp/err"))"
for label in "nominal " "offset hip_flexion +1 deg" "noise all 0.5 deg" "cutoff 8 Hz" "time x1.1"; do
  grep -q "^$label" "$tmp/out" || fail "no row '$label'"
done
[ "$(grep -c 'knee_flexion' "$tmp/out")" -ge 5 ] || fail "a knee row per case"
grep -q ' +- ' "$tmp/out" || fail "noise rows give mean +- sd"
[ "$(wc -l <"$tmp/s.csv")" = 11 ] || fail "csv: header + 5 cases x 2 gencoords, found $(wc -l <"$tmp/s.csv") lines"
head -1 "$tmp/s.csv" | grep -q '^case,kind,perturbed,value,value_unit,trials,gencoord,peak_abs_tau' || fail "csv header"
grep -q '^"noise all 0.5 deg",noise,all,0.5,deg,5,hip_flexion,' "$tmp/s.csv" || fail "csv noise row"
# determinism: same seed, same bytes; another seed, other noise numbers
grep -v '^wrote ' "$tmp/out" >"$tmp/out1"
run $P --offset hip_flexion=1 --noise 0.5 --trials 5 --seed 7 --cutoff 8 --time-scale 1.1
cmp -s "$tmp/out" <(sed '$d' "$tmp/out1") || fail "same seed, different output"
run $P --noise 0.5 --trials 5 --seed 8
grep '^noise' "$tmp/out" >"$tmp/n8"
grep '^noise' "$tmp/out1" >"$tmp/n7"
cmp -s "$tmp/n7" "$tmp/n8" && fail "seed 8 gave the same noise row as seed 7"

# the nominal peak |tau| equals the largest |q_torque| of 'dynsim run' on the same params
mkdir "$tmp/run"
"$cli" run $P --out-dir "$tmp/run" --quiet || fail "dynsim run failed"
python3 - "$tmp/run/inverse.mot" "$tmp/s.csv" <<'PY' || fail "nominal peak differs from dynsim run"
import csv, sys
lines = open(sys.argv[1]).read().split("\n")
names = lines[12].rstrip("\t").split("\t")
rows = [list(map(float, l.split())) for l in lines[13:] if l.strip()]
peak = {q: max(abs(r[names.index(q + "_torque")]) for r in rows) for q in ("hip_flexion", "knee_flexion")}
bad = 0
for r in csv.DictReader(open(sys.argv[2])):
    if r["kind"] == "nominal":
        # both printed with >= 10 significant digits: relative 1e-9
        if abs(float(r["peak_abs_tau"]) - peak[r["gencoord"]]) > 1e-9 * peak[r["gencoord"]]:
            print("nominal %s: %s vs %s" % (r["gencoord"], r["peak_abs_tau"], peak[r["gencoord"]]))
            bad = 1
sys.exit(bad)
PY

if [ "$fails" != 0 ]; then
  echo "sensitivity.sh: $fails failures"
  exit 1
fi
echo "sensitivity.sh: all passed"
