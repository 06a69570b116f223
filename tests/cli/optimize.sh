#!/usr/bin/env bash
# optimize.sh -- CLI test of 'dynsim optimize' (STYLE T9): usage errors, refusal to overwrite
# an input, and a small run whose optimized.msl is read back (dynsim check) with the values
# the summary table printed. Budget: 20 evaluations of 0.3 s simulations (about 1 s; ~3 s
# under ASan). Usage: bash tests/cli/optimize.sh path/to/dynsim (from the repo root).
set -u
cli="$1"
fails=0
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }

jnt="$(realpath models/kick/kick.jnt)"
msl="$(realpath models/kick/kick.msl)"
cat >"$tmp/params.txt" <<P
joint_file $jnt
muscle_file $msl
kinetics_file none
output_motion_file none
start_time 0.0
end_time 0.3
step_size 0.01
hip_flexion -25.0 0.0
knee_flexion 100.0 0.0
P
# target: 4 rows of a slow made-up motion (the fit need not be good for this test)
printf 'name t\ndatacolumns 3\ndatarows 4\nendheader\ntime hip_flexion knee_flexion\n0 -25 100\n0.1 -26 80\n0.2 -24 40\n0.3 -15 20\n' >"$tmp/target.mot"

# usage
"$cli" optimize --help >"$tmp/out" 2>&1 || fail "--help exit"
grep -q '^usage: dynsim optimize PARAMS --target TARGET.mot' "$tmp/out" || fail "--help text"
"$cli" optimize "$tmp/params.txt" >"$tmp/out" 2>"$tmp/err"
[ $? = 1 ] || fail "missing --target: exit code"
[ "$(cat "$tmp/err")" = "dynsim: optimize: expected PARAMS and --target TARGET.mot (see dynsim optimize --help)" ] || fail "missing --target: stderr: $(cat "$tmp/err")"
"$cli" optimize "$tmp/params.txt" --target "$tmp/target.mot" --max-evals x >"$tmp/out" 2>"$tmp/err"
[ $? = 1 ] || fail "--max-evals x: exit code"
[ "$(cat "$tmp/err")" = "dynsim: optimize: --max-evals expects a non-negative integer, found 'x'" ] || fail "--max-evals x: stderr: $(cat "$tmp/err")"
"$cli" optimize "$tmp/params.txt" --target "$tmp/target.mot" --muscles rect_fem,nope >"$tmp/out" 2>"$tmp/err"
[ $? = 2 ] || fail "unknown muscle: exit code"
grep -q 'expected a muscle of the model to optimize, found "nope"' "$tmp/err" || fail "unknown muscle: stderr: $(cat "$tmp/err")"

# never overwrite an input: -o naming the params' muscle file, and the target named optimized.mot
"$cli" optimize "$tmp/params.txt" --target "$tmp/target.mot" -o "$msl" --max-evals 5 >"$tmp/out" 2>"$tmp/err"
[ $? = 2 ] || fail "-o input: exit code"
[ "$(cat "$tmp/err")" = "dynsim: $msl: refusing to overwrite an input file with an output" ] || fail "-o input: stderr: $(cat "$tmp/err")"
cp "$tmp/target.mot" "$tmp/optimized.mot"
"$cli" optimize "$tmp/params.txt" --target "$tmp/optimized.mot" --max-evals 5 --quiet >"$tmp/out" 2>"$tmp/err"
[ $? = 2 ] || fail "target = optimized.mot: exit code"
[ ! -e "$tmp/optimized.msl" ] || fail "target = optimized.mot: optimized.msl written anyway"
rm -f "$tmp/optimized.mot"

# a small run: exit 0, the three outputs, progress lines on stderr (not a terminal)
"$cli" optimize "$tmp/params.txt" --target "$tmp/target.mot" --max-evals 20 --stages 1 \
  --threads 2 --seed 3 -o "$tmp/out.msl" >"$tmp/out" 2>"$tmp/err"
[ $? = 0 ] || fail "run: exit code; stderr: $(cat "$tmp/err")"
for f in out.msl optimized.mot optimized_params.txt; do [ -s "$tmp/$f" ] || fail "run: $f missing"; done
grep -q '^dynsim optimize: .* evaluations, final run, best RMS .* (final)$' "$tmp/err" || fail "run: progress lines: $(cat "$tmp/err")"
# the default method has no horizon stages: the progress never claims one
! grep -q 'stage [0-9]*/' "$tmp/err" || fail "run: progress names a horizon stage: $(cat "$tmp/err")"
grep -q '^  hip_flexion ' "$tmp/out" || fail "run: per-joint RMS table"
grep -q 'inv.dyn.' "$tmp/out" || fail "run: moments table"
"$cli" check "$tmp/out.msl" >/dev/null 2>&1 || fail "run: dynsim check out.msl"
# the msl holds the printed pulses: the table prints 4 decimals, so compare at 5e-5
for m in rect_fem glut_max2 med_gas; do
  printed="$(awk -v m="$m" '$1 == m && NF == 4 {print $2, $3, $4; exit}' "$tmp/out")"
  stored="$(awk -v m="$m" '$1 == "beginmuscle" {cur = $2} cur == m && $1 == "onset" {on = $2}
                         cur == m && $1 == "offset" {off = $2} cur == m && $1 == "level" {lev = $2}
                         END {print on, off, lev}' "$tmp/out.msl")"
  ok="$(awk -v a="$printed" -v b="$stored" 'BEGIN {split(a, x, " "); split(b, y, " "); ok = 1;
        for (i = 1; i <= 3; i++) { d = x[i] - y[i]; if (d < 0) d = -d; if (!(d <= 5e-5) || y[i] == "") ok = 0 }
        print ok}')"
  [ "$ok" = 1 ] || fail "run: $m printed '$printed' but out.msl has '$stored'"
done
# the motion has the r*F columns the moments table is made of
head -20 "$tmp/optimized.mot" | grep -q 'rect_fem_torque_hip_flexion' || fail "run: optimized.mot lacks r*F columns"

# issue 11: --threads 1 and --threads 2 give bit-identical .msl files (one seed)
mkdir -p "$tmp/t1" "$tmp/t2" "$tmp/s"
for n in 1 2; do
  "$cli" optimize "$tmp/params.txt" --target "$tmp/target.mot" --max-evals 40 --threads $n \
    --seed 5 --quiet -o "$tmp/t$n/out.msl" || fail "threads $n: exit code"
done
cmp -s "$tmp/t1/out.msl" "$tmp/t2/out.msl" || fail "--threads 1 and 2 give different .msl files"

# --static-only: static.mot with activations, excitations and residuals; dynsim plot draws it
"$cli" optimize "$tmp/params.txt" --target "$tmp/target.mot" --static-only -o "$tmp/s/x.msl" \
  >"$tmp/out" 2>"$tmp/err" || fail "--static-only: exit code; stderr: $(cat "$tmp/err")"
[ -s "$tmp/s/static.mot" ] || fail "--static-only: static.mot missing"
[ ! -e "$tmp/s/x.msl" ] || fail "--static-only wrote a muscle file"
for c in rect_fem_act rect_fem_exc rect_fem_pulse_exc hip_flexion_torque hip_flexion_musc_torque \
         knee_flexion_resid_torque; do
  head -20 "$tmp/s/static.mot" | grep -qw "$c" || fail "--static-only: column $c missing"
done
grep -q 'forward run of the guess vs target: RMS' "$tmp/out" || fail "--static-only: guess RMS"
grep -q 'rows: .* feasible, largest' "$tmp/out" || fail "--static-only: residual line"
if command -v gnuplot >/dev/null; then
  "$cli" plot "$tmp/s/static.mot" --columns rect_fem_act,rect_fem_exc,hip_flexion_resid_torque \
    -o "$tmp/s/static.png" >/dev/null 2>&1 || fail "plot static.mot"
  [ -s "$tmp/s/static.png" ] || fail "plot static.mot: no png"
fi
"$cli" optimize "$tmp/params.txt" --target "$tmp/target.mot" --static-only --muscles all \
  -o "$tmp/s/y.msl" >"$tmp/out" 2>"$tmp/err" || fail "--muscles all: exit code: $(cat "$tmp/err")"
grep -q '^  iliopsoas ' "$tmp/out" || fail "--muscles all: iliopsoas not in the guess table"

# bad input: target without a compared column; target beyond the params' end_time
printf 'name t\ndatacolumns 2\ndatarows 2\nendheader\ntime hip_flexion\n0 -25\n0.3 -15\n' >"$tmp/nocol.mot"
"$cli" optimize "$tmp/params.txt" --target "$tmp/nocol.mot" >"$tmp/out" 2>"$tmp/err"
[ $? = 2 ] || fail "no knee column: exit code"
# file:line of the column names (line 5 of nocol.mot)
grep -q 'nocol.mot:5: expected a "knee_flexion" column in the target motion (a compared gencoord), found none' "$tmp/err" ||
  fail "no knee column: stderr: $(cat "$tmp/err")"
# a target that ends before the params' start_time: its last row (line 7) is named
printf 'name t\ndatacolumns 3\ndatarows 2\nendheader\ntime hip_flexion knee_flexion\n-0.5 -25 100\n-0.2 -15 20\n' >"$tmp/early.mot"
"$cli" optimize "$tmp/params.txt" --target "$tmp/early.mot" >"$tmp/out" 2>"$tmp/err"
[ $? = 2 ] || fail "target before start_time: exit code"
grep -q "early.mot:7: expected at least 2 target rows at or after start_time 0 s of .*params.txt, found 0 (the target ends at -0.2 s)" "$tmp/err" ||
  fail "target before start_time: stderr: $(cat "$tmp/err")"
printf 'name t\ndatacolumns 3\ndatarows 3\nendheader\ntime hip_flexion knee_flexion\n0 -25 100\n0.3 -15 20\n0.5 -15 20\n' >"$tmp/long.mot"
"$cli" optimize "$tmp/params.txt" --target "$tmp/long.mot" >"$tmp/out" 2>"$tmp/err"
[ $? = 2 ] || fail "target past end_time: exit code"
grep -q "long.mot:8: expected target times within the params' span \[0, 0.3\] s" "$tmp/err" ||
  fail "target past end_time: stderr: $(cat "$tmp/err")"
# --excitation nodes:N: N piecewise-linear nodes per muscle, written as a linear_function
# excitation of time with the N node times (plus the params' end_time, holding the last value)
mkdir -p "$tmp/nd"
"$cli" optimize "$tmp/params.txt" --target "$tmp/target.mot" --excitation nodes:4 --max-evals 30 \
  --threads 2 -o "$tmp/nd/out.msl" >"$tmp/out" 2>"$tmp/err" || fail "nodes:4: exit code: $(cat "$tmp/err")"
grep -q 'excitation at 4 nodes, t = 0.0000 .. 0.3000 s every 0.1000 s' "$tmp/out" ||
  fail "nodes:4: node table header: $(cat "$tmp/out")"
[ "$(awk '$1 == "rect_fem" && NF == 5' "$tmp/out" | wc -l)" -ge 1 ] || fail "nodes:4: node values row"
"$cli" check "$tmp/nd/out.msl" >/dev/null 2>&1 || fail "nodes:4: dynsim check out.msl"
npt="$(awk '$1 == "beginmuscle" {cur = $2} cur == "rect_fem" && $1 == "beginexcitation" {on = 1; next}
            on && $1 == "endexcitation" {on = 0} on && NF == 2 {n++} END {print n + 0}' "$tmp/nd/out.msl")"
[ "$npt" = 4 ] || fail "nodes:4: rect_fem excitation has $npt points, expected 4"
grep -q '^excitation_format linear' "$tmp/nd/out.msl" || fail "nodes:4: no linear excitation"
mkdir -p "$tmp/nd1"
"$cli" optimize "$tmp/params.txt" --target "$tmp/target.mot" --excitation nodes:4 --max-evals 30 \
  --threads 1 --quiet -o "$tmp/nd1/out.msl" || fail "nodes:4 --threads 1: exit code"
cmp -s "$tmp/nd/out.msl" "$tmp/nd1/out.msl" || fail "nodes:4: --threads 1 and 2 give different .msl files"
"$cli" optimize "$tmp/params.txt" --target "$tmp/target.mot" --excitation nodes:1 >"$tmp/out" 2>"$tmp/err"
[ $? = 1 ] || fail "--excitation nodes:1: exit code"
grep -q 'expects pulse or nodes:N with N >= 2' "$tmp/err" || fail "nodes:1: $(cat "$tmp/err")"
"$cli" optimize "$tmp/params.txt" --target "$tmp/target.mot" --excitation nodes:4 --method sampling \
  >"$tmp/out" 2>"$tmp/err"
[ $? = 2 ] || fail "nodes with sampling: exit code"
grep -q 'nodes need method cmaes' "$tmp/err" || fail "nodes with sampling: $(cat "$tmp/err")"

# --restarts: K searches, the spread table of the runs near the best
mkdir -p "$tmp/rs"
"$cli" optimize "$tmp/params.txt" --target "$tmp/target.mot" --max-evals 30 --restarts 2 \
  --threads 2 -o "$tmp/rs/out.msl" >"$tmp/out" 2>"$tmp/err" || fail "--restarts: exit code"
grep -q '^uniqueness: [12] of 2 runs within 0.1 deg RMS of the best' "$tmp/out" ||
  fail "--restarts: no spread table: $(cat "$tmp/out")"
[ "$(grep -c '^  rect_fem ' "$tmp/out")" -ge 3 ] || fail "--restarts: spread rows"

# --time-limit: a large budget stopped after 1 s of search, the best so far still written
start=$(date +%s)
mkdir -p "$tmp/tl"
"$cli" optimize "$tmp/params.txt" --target "$tmp/target.mot" --max-evals 100000 --time-limit 1 \
  --threads 2 -o "$tmp/tl/out.msl" >"$tmp/out" 2>"$tmp/err" || fail "--time-limit: exit code"
[ -s "$tmp/tl/out.msl" ] || fail "--time-limit: no .msl"
grep -q 'stopped by the time limit' "$tmp/out" || grep -q ' evaluations (' "$tmp/out" ||
  fail "--time-limit: report"
el=$(( $(date +%s) - start ))
[ $el -le 60 ] || fail "--time-limit 1 took $el s"

[ $fails = 0 ] && echo "optimize.sh: all passed"
exit $((fails > 0))
