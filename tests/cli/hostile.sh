#!/usr/bin/env bash
# hostile.sh -- CLI test of issue 17 (hostile input): no crash, no silent success, no lost or
# clobbered file. Exit codes 1 usage / 2 input / 3 simulation; every subcommand refuses an
# output equal to an input; special files are never replaced; SIGTERM leaves nothing in the
# output directory and exits 128+15; stdout write errors are errors; plot checks its file and
# escapes user text for gnuplot; PDFs are reproducible; optimize -o sub/x.msl writes into sub/.
# Usage: bash tests/cli/hostile.sh path/to/dynsim (run from the repo root, as ctest does).
set -u
cli="$(realpath "$1")"
fails=0
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
# expect CODE STDERR-SUBSTRING ARGS...: exit code and a part of stderr
expect() {
  local code="$1" msg="$2"
  shift 2
  "$cli" "$@" >"$tmp/out" 2>"$tmp/err"
  local rc=$?
  [ "$rc" = "$code" ] || fail "$*: exit $rc, expected $code ($(head -c 300 "$tmp/err"))"
  grep -qF -- "$msg" "$tmp/err" || fail "$*: stderr '$(head -c 300 "$tmp/err")' lacks '$msg'"
}
jnt="$(realpath models/kick/kick.jnt)"
msl="$(realpath models/kick/kick.msl)"
ktx="$(realpath data/inverse.ktx)"
mkdir -p "$tmp/lab"
P="$tmp/lab/params.txt"
params() { # params FILE [extra lines...]: a short forward kick
  local f="$1"
  shift
  { printf 'joint_file %s\nmuscle_file %s\nkinetics_file none\nstart_time 0\nend_time 0.05\n' "$jnt" "$msl"
    printf 'step_size 0.01\nhip_flexion -10 0\nknee_flexion 70 0\n'
    for l in "$@"; do printf '%s\n' "$l"; done; } >"$f"
}

# ---- item 1: a model with no coordinates is refused, not a crash
printf 'name g\nbeginsegment ground\nendsegment\nbeginsegment a\nmass 1\nmasscenter 0 0 0\ninertia 1 0 0 0 1 0 0 0 1\nendsegment\nbeginjoint w\nsegments ground a\norder t r1 r2 r3\naxis1 1 0 0\naxis2 0 1 0\naxis3 0 0 1\ntx constant 0\nty constant 0\ntz constant 0\nr1 constant 0\nr2 constant 0\nr3 constant 0\nendjoint\n' >"$tmp/lab/weld.jnt"
printf 'joint_file weld.jnt\nmuscle_file none\noutput_motion_file w.mot\nend_time 0.05\n' >"$tmp/lab/weld.txt"
expect 2 "weld.jnt: expected a model with at least one coordinate to simulate" run "$tmp/lab/weld.txt"
[ ! -e "$tmp/lab/w.mot" ] || fail "zero-coordinate run left w.mot"

# ---- item 13: coincident path points give no table of nan with exit 0
sed 's/^r3 constant 0$/r3 function f1(q)/' "$tmp/lab/weld.jnt" >"$tmp/lab/hinge.jnt"
printf 'begingencoord q\nrange -90 90\nendgencoord\nbeginfunction f1\n(-90, -90)\n(90, 90)\nendfunction\n' >>"$tmp/lab/hinge.jnt"
printf 'beginmuscle m\nbeginpoints\n0 0 0 segment ground\n0 0 0 segment a\nendpoints\nmax_force 100\noptimal_fiber_length 0.1\ntendon_slack_length 0.2\nendmuscle\n' >"$tmp/lab/coinc.msl"
expect 2 "coinc.msl: muscle m: expected a finite length and moment arms at this pose, found nan" geometry "$tmp/lab/hinge.jnt" "$tmp/lab/coinc.msl" --at q=0

# ---- issue 13 item 6: describe and geometry print the model's warnings with file:line
sed 's/^range -90 90$/range -90 90\ndefault_value 120/' "$tmp/lab/hinge.jnt" >"$tmp/lab/dv.jnt"
expect 0 "dynsim: warning: $tmp/lab/dv.jnt:24: gencoord q: default_value 120 is outside its range [-90, 90] (used as given)" describe "$tmp/lab/dv.jnt"

# ---- items 2, 12: a row count beyond the limit, tolerance 10, a .ktx value of 1e300: exit 2
params "$P" "end_time 1e9" "output_motion_file o.mot"
expect 2 "params.txt:9: expected at most 1000000 output rows" run "$P"
params "$P" "tolerance 10"
expect 2 "params.txt:9: expected \"tolerance\" in (0, 1)" run "$P"
sed '10s/^0.050000 -10.504785/0.050000 1e300/' "$ktx" >"$tmp/lab/big.ktx"
printf 'joint_file %s\nkinetics_file big.ktx\noutput_motion_file o.mot\n' "$jnt" >"$tmp/lab/inv.txt"
expect 2 "big.ktx:10: frame 6, value 2 (element \"hip_flexion_gcv_10\"): expected a magnitude" run "$tmp/lab/inv.txt"
# an absurd start (knee at -9e11 deg/s, found by fuzz_run) against the knee's stiff restraint:
# every integrator gives up with exit 3 and writes nothing, instead of running for ever (CVODE at
# its step limit; RK-Merson and CPodes at theirs, src/sim/ode.c kSimbodyStepLimit). Within 30 s each:
# the limits take 0.5 s (CVODE), 0.04 s and 0.6 s here.
for integ in cvode rk_merson cpodes; do
  params "$P" "integrator $integ" "output_motion_file fast.mot" "knee_flexion 82 -90e10"
  start=$(date +%s)
  expect 3 "failed" run "$P"
  [ $(($(date +%s) - start)) -le 30 ] || fail "absurd start with $integ: over 30 s"
  [ ! -e "$tmp/lab/fast.mot" ] || fail "absurd start with $integ left fast.mot"
done
# usage errors stay 1
expect 1 "unknown command" bogus
expect 1 "--tolerance expects a number in (0, 1)" run "$P" --tolerance 10

# ---- item 13: run says which mode it chose; a .ktx that prescribes nothing is a warned forward run
"$cli" run data/params_inverse.txt --out-dir "$tmp/lab" >"$tmp/out" 2>"$tmp/err" || fail "inverse run"
grep -q "^inverse dynamics: every gencoord prescribed by .*inverse.ktx" "$tmp/out" || fail "inverse run: mode line"
sed '4s/hip_flexion_gcv_10/foo_gcv_10/; 4s/knee_flexion_gcv_10/bar_gcv_10/' "$ktx" >"$tmp/lab/nomatch.ktx"
printf 'joint_file %s\nkinetics_file nomatch.ktx\noutput_motion_file nm.mot\nend_time 0.05\nhip_flexion -10 0\nknee_flexion 70 0\n' "$jnt" >"$tmp/lab/nm.txt"
expect 0 "nomatch.ktx: no column prescribes a gencoord" run "$tmp/lab/nm.txt"

# ---- item 3: stdout that cannot be written is an error
if [ -w /dev/full ]; then
  "$cli" describe "$jnt" --json >/dev/full 2>"$tmp/err"
  [ $? = 2 ] || fail "describe --json > /dev/full: exit code"
  grep -q "cannot write standard output" "$tmp/err" || fail "describe > /dev/full: message"
  "$cli" --version >/dev/full 2>/dev/null
  [ $? = 2 ] || fail "--version > /dev/full: exit code"
fi

# ---- items 3, 10, 15: plot (needs gnuplot)
"$cli" run data/params_inverse.txt --out-dir "$tmp/lab" --quiet || fail "inverse run for plot"
mot="$tmp/lab/inverse.mot"
if command -v gnuplot >/dev/null; then
  # a gnuplot that "succeeds" on a full disk: a truncated PNG, exit 0
  mkdir -p "$tmp/fakebin"
  printf '#!/bin/sh\nout=$(sed -n "s/^set output .\\(.*\\).$/\\\\1/p" "$1")\nprintf "\\\\211PNG\\\\r\\\\n" >"$out"\nexit 0\n' >"$tmp/fakebin/gnuplot"
  chmod +x "$tmp/fakebin/gnuplot"
  PATH="$tmp/fakebin:$PATH" "$cli" plot "$mot" -o "$tmp/lab/trunc.png" >"$tmp/out" 2>"$tmp/err"
  [ $? = 2 ] || fail "truncated plot: exit code ($(cat "$tmp/err"))"
  grep -q "incomplete" "$tmp/err" || fail "truncated plot: message '$(cat "$tmp/err")'"
  grep -q wrote "$tmp/out" && fail "truncated plot: says wrote"
  [ -z "$(ls "$tmp/lab" | grep trunc)" ] || fail "truncated plot: left $(ls "$tmp/lab" | grep trunc)"
  # --title with a newline is refused; a file name with one never reaches gnuplot as a command
  expect 1 "--title expects printable text" plot "$mot" --title "$(printf 'x\nsystem("touch %s/PWNED")' "$tmp")" -o "$tmp/t.png"
  evil="$(printf 'e\nsystem(%stouch PWNED2%s)\n' "'" "'").mot"
  cp "$mot" "$tmp/$evil"
  (cd "$tmp" && "$cli" plot "$evil" -o e.svg >/dev/null 2>&1) || fail "plot of a file with a newline in its name"
  [ ! -e "$tmp/PWNED" ] && [ ! -e "$tmp/PWNED2" ] || fail "gnuplot ran a command from a name"
  rm -f "$tmp/$evil"
  # PDFs are reproducible (no wall-clock /CreationDate)
  "$cli" plot "$mot" -o "$tmp/a.pdf" >/dev/null 2>&1 || fail "pdf 1"
  sleep 1
  "$cli" plot "$mot" -o "$tmp/b.pdf" >/dev/null 2>&1 || fail "pdf 2"
  cmp -s "$tmp/a.pdf" "$tmp/b.pdf" || fail "two PDF plots of one file differ"
fi

# ---- items 5, 6, 7: one guard for every output
params "$P" "output_motion_file same.mot" "output_kinetics_file same.mot"
expect 2 "two outputs are the same file" run "$P"
[ -z "$(ls "$tmp/lab" | grep same)" ] || fail "duplicate outputs: left $(ls "$tmp/lab" | grep same)"
mkdir -p "$tmp/lab/adir"
params "$P" "output_motion_file adir"
expect 2 "found a directory" run "$P"
[ -d "$tmp/lab/adir" ] || fail "output = directory: the directory is gone"
params "$P" "output_motion_file /dev/null"
"$cli" run "$P" --quiet || fail "output_motion_file /dev/null: exit code"
[ -c /dev/null ] || fail "/dev/null is no longer a character device"
# all or nothing: the second output cannot be written, so the first is not left either
params "$P" "output_motion_file first.mot" "output_kinetics_file nodir/second.ktx"
expect 2 "second.ktx" run "$P"
[ ! -e "$tmp/lab/first.mot" ] || fail "partial output set: first.mot left behind"
[ -z "$(ls "$tmp/lab" | grep tmp)" ] || fail "partial output set: temporaries $(ls "$tmp/lab" | grep tmp)"

# ---- the table: every subcommand with an output equal to an input is refused (exit 2) and the
# input keeps its bytes. check, describe, geometry and view write no file.
cp "$jnt" "$tmp/lab/k.jnt"; cp "$msl" "$tmp/lab/k.msl"
J="$tmp/lab/k.jnt"; M="$tmp/lab/k.msl"
params "$P" "output_motion_file $J"
sed -i "s#^joint_file .*#joint_file $J#; s#^muscle_file .*#muscle_file $M#" "$P"
sum_before="$(cat "$J" "$M" "$P" | md5sum)"
expect 2 "refusing to overwrite an input file" run "$P"
params "$P" "output_motion_file o.mot"
sed -i "s#^joint_file .*#joint_file $J#; s#^muscle_file .*#muscle_file $M#" "$P"
sum_before="$(cat "$J" "$M" "$P" | md5sum)"
printf 'name t\ndatacolumns 3\ndatarows 2\nendheader\ntime hip_flexion knee_flexion\n0 -10 70\n0.05 -11 60\n' >"$tmp/lab/target.mot"
expect 2 "refusing to overwrite an input file" optimize "$P" --target "$tmp/lab/target.mot" -o "$M" --max-evals 2 --quiet
cp data/params_inverse.txt "$tmp/lab/pi.txt"
sed -i "s#^joint_file .*#joint_file $J#; s#^kinetics_file .*#kinetics_file $ktx#" "$tmp/lab/pi.txt"
for victim in "$J" "$tmp/lab/pi.txt"; do
  expect 2 "refusing to overwrite an input file" sensitivity "$tmp/lab/pi.txt" --cutoff 8 --csv "$victim"
done
cp "$mot" "$tmp/lab/m.svg"
expect 2 "refusing to overwrite an input file" plot "$tmp/lab/m.svg" -o "$tmp/lab/m.svg"
cp "$mot" "$tmp/lab/m.gif"
expect 2 "refusing to overwrite an input file" animate "$J" "$M" "$tmp/lab/m.gif" -o "$tmp/lab/m.gif" --quiet
expect 2 "refusing to overwrite an input file" animate "$J" "$M" "$mot" -o "$tmp/lab/m.gif" --ghost "$tmp/lab/m.gif" --quiet
[ "$(cat "$J" "$M" "$P" | md5sum)" = "$sum_before" ] || fail "an input changed"
cmp -s "$mot" "$tmp/lab/m.svg" || fail "plot input changed"
cmp -s "$mot" "$tmp/lab/m.gif" || fail "animate input changed"

# ---- item 9: optimize -o sub/opt.msl writes its side outputs into sub/, not sub/sub/
mkdir -p "$tmp/lab/sub"
params "$P" "output_motion_file none"
(cd "$tmp/lab" && "$cli" optimize params.txt --target target.mot -o sub/opt.msl --max-evals 2 --quiet) >/dev/null 2>"$tmp/err" || fail "optimize -o sub/opt.msl: $(cat "$tmp/err")"
for f in opt.msl optimized.mot optimized_params.txt; do
  [ -e "$tmp/lab/sub/$f" ] || fail "optimize -o sub/opt.msl: no sub/$f"
done
[ ! -e "$tmp/lab/sub/sub" ] || fail "optimize -o sub/opt.msl: wrote into sub/sub/"

# ---- item 8: SIGTERM during a long run leaves nothing in the output directory, exit 128+15
mkdir -p "$tmp/sig"
params "$P" "output_motion_file long.mot" "output_kinetics_file long.ktx"
sed -i 's/^end_time .*/end_time 1900/; s/^step_size .*/step_size 0.002/' "$P"
"$cli" run "$P" --out-dir "$tmp/sig" --quiet >/dev/null 2>&1 &
pid=$!
sleep 2
kill -TERM "$pid"
wait "$pid"
rc=$?
[ "$rc" = 143 ] || fail "SIGTERM: exit $rc, expected 143"
[ -z "$(ls -A "$tmp/sig")" ] || fail "SIGTERM: left $(ls -A "$tmp/sig")"

# ---- item 7: optimize and animate are all-or-nothing when their last output cannot be written
# (a symlink to /dev/full is written through, and fails with ENOSPC after the other outputs)
mkdir -p "$tmp/full"
params "$tmp/full/target.txt" "output_motion_file target.mot"
"$cli" run "$tmp/full/target.txt" --quiet 2>"$tmp/err" || fail "target for /dev/full: $(cat "$tmp/err")"
params "$tmp/full/params.txt"
mkdir -p "$tmp/full/sub"
ln -s /dev/full "$tmp/full/sub/optimized.mot"
"$cli" optimize "$tmp/full/params.txt" --target "$tmp/full/target.mot" -o "$tmp/full/sub/o.msl" \
  --max-evals 2 --quiet >/dev/null 2>"$tmp/err"
rc=$?
[ "$rc" = 2 ] || fail "optimize, optimized.mot on a full disk: exit $rc, expected 2 ($(cat "$tmp/err"))"
[ "$(ls -A "$tmp/full/sub")" = optimized.mot ] || fail "optimize on a full disk left $(ls -A "$tmp/full/sub")"
mkdir -p "$tmp/full/frames"
ln -s /dev/full "$tmp/full/k.gif"
"$cli" animate "$jnt" "$msl" data/kick.mot -o "$tmp/full/k.gif" --size 160x180 --fps 10 \
  --frames-png "$tmp/full/frames" --quiet >/dev/null 2>"$tmp/err"
rc=$?
[ "$rc" = 2 ] || fail "animate to a full disk: exit $rc, expected 2 ($(cat "$tmp/err"))"
[ -z "$(ls -A "$tmp/full/frames")" ] || fail "animate to a full disk left $(ls -A "$tmp/full/frames" | wc -l) frames"

# ---- item 12: exit 4 (internal: out of memory here). The smallest address-space limit at which
# check reads a 3-row motion is found first (it depends on the shared libraries), then at that
# limit a 600000-row motion (11 MB of text, about 40 MB as values and row buffers) cannot be
# read: "out of memory", exit 4, never a crash.
printf 'datacolumns 2\nendheader\ntime a\n0 1\n1 2\n2 3\n' >"$tmp/small.mot"
awk 'BEGIN { print "datacolumns 4"; print "endheader"; print "time a b c";
             for (i = 0; i < 600000; i++) print i, 1.5, 2.5, 3.5 }' >"$tmp/big.mot"
lim=""
# (a sanitizer runtime reserves terabytes of address space: no limit can apply there)
if ldd "$cli" 2>/dev/null | grep -q -e libasan -e libtsan; then lim=skip; fi
for v in 40000 60000 80000 100000 120000 160000 200000 300000 400000; do
  [ -z "$lim" ] || break
  if (ulimit -v $v && "$cli" check "$tmp/small.mot" >/dev/null 2>&1); then lim=$v; break; fi
done
if [ "$lim" = skip ]; then
  :
elif [ -n "$lim" ]; then
  (ulimit -v $lim && exec "$cli" check "$tmp/big.mot") >/dev/null 2>"$tmp/err"
  rc=$?
  [ "$rc" = 4 ] || fail "check under ulimit -v $lim: exit $rc, expected 4 ($(cat "$tmp/err"))"
  grep -q "out of memory" "$tmp/err" || fail "out of memory: message $(cat "$tmp/err")"
else
  fail "no address-space limit up to 400 MB lets check read a 3-row motion"
fi

[ "$fails" = 0 ] && echo "hostile.sh: all checks passed"
exit $((fails > 0))
