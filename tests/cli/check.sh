#!/usr/bin/env bash
# check.sh -- CLI test of 'dynsim check' (STYLE T9): exit codes 0 / 1 / 2, the exact stdout
# summary lines and the exact stderr error lines. Usage: bash tests/cli/check.sh path/to/dynsim
# (run from the repo root, as ctest does).
set -u
cli="$1"
fails=0
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

# expect CODE "STDOUT" "STDERR" ARGS...: run, compare exit code and both streams exactly
expect() {
  local code="$1" out="$2" err="$3"
  shift 3
  "$cli" check "$@" >"$tmp/out" 2>"$tmp/err"
  local rc=$?
  if [ "$rc" != "$code" ]; then
    echo "FAIL: check $*: exit $rc, expected $code"; fails=$((fails + 1))
  fi
  if [ "$(cat "$tmp/out")" != "$out" ]; then
    echo "FAIL: check $*: stdout"; echo "  got:      $(cat "$tmp/out")"; echo "  expected: $out"
    fails=$((fails + 1))
  fi
  if [ "$(cat "$tmp/err")" != "$err" ]; then
    echo "FAIL: check $*: stderr"; echo "  got:      $(cat "$tmp/err")"; echo "  expected: $err"
    fails=$((fails + 1))
  fi
}

g=tests/io/good
b=tests/io/bad

# usage
"$cli" check --help >"$tmp/out" 2>&1 || { echo "FAIL: --help exit"; fails=$((fails + 1)); }
grep -q '^usage: dynsim check \[--model JNT\] \[--strict\] FILE...$' "$tmp/out" || { echo "FAIL: --help text"; fails=$((fails + 1)); }
grep -q 'exit codes: 0 every file parsed, 1 usage error, 2 a file did not parse' "$tmp/out" || { echo "FAIL: --help exit codes"; fails=$((fails + 1)); }
expect 1 "" "dynsim: check: expected at least one FILE (see dynsim check --help)"
expect 1 "" "dynsim: check: unknown option '--bogus' (see dynsim check --help)" --bogus $g/mot_simm.mot
expect 1 "" "dynsim: check: --model needs a joint file (see dynsim check --help)" --model

# one summary line per good file
expect 0 "$g/mot_simm.mot: motion: 3 rows, 4 columns (time hip_flexion knee_flexion rect_fem_frc)" "" \
  $g/mot_simm.mot
expect 0 "$g/mot_opensim.mot: motion: 2 rows, 3 columns (time hip_flexion knee_flexion), radians" "" \
  $g/mot_opensim.mot
expect 0 "$g/ktx_order.ktx: kinetics: 2 frames, 2 elements, otherdata 0
$g/params_crlf.txt: params: 0 to 2.5 s, step 0.01 s, joint_file none, muscle_file $g/a.msl, kinetics_file none, 1 initial values" "" \
  $g/ktx_order.ktx $g/params_crlf.txt
expect 0 "$g/params_full.txt: params: 0 to 1 s, step 0.005 s, joint_file $g/kick.jnt, muscle_file $g/kick muscles.msl, kinetics_file /abs/path/inverse.ktx, 5 initial values, 1 warning" \
  "dynsim: warning: $g/params_full.txt:31: \"output_contact_forces yes\" is not supported by dynsim and is ignored" \
  $g/params_full.txt
# --strict: every warning is an error (exit 2), the summary line is still printed
expect 2 "$g/params_full.txt: params: 0 to 1 s, step 0.005 s, joint_file $g/kick.jnt, muscle_file $g/kick muscles.msl, kinetics_file /abs/path/inverse.ktx, 5 initial values, 1 warning" \
  "dynsim: $g/params_full.txt:31: \"output_contact_forces yes\" is not supported by dynsim and is ignored (warning; an error under --strict)
dynsim: check: --strict: 1 warning counted as error" \
  --strict $g/params_full.txt
# issue 17 item 13: silent acceptance now warns with file:line
printf 'name t\nbeginsegment ground\nendsegment\nbeginsegment a\nmass 1\nmasscenter 0 0 0\ninertia 1 0 0 0 1 0 0 0 1\nendsegment\nbeginjoint j\nsegments ground a\norder t r1 r2 r3\naxis1 1 0 0\naxis2 0 1 0\naxis3 0 0 1\ntx constant 0\nty constant 0\ntz constant 0\nr1 constant 0\nr2 constant 0\nr3 function f1(q)\nendjoint\nbegingencoord q\nrange -90 90\ndefault_value 120\nendgencoord\nbeginfunction f1\n(-90, -90)\n(90, 90)\nendfunction\n' >"$tmp/dv.jnt"
expect 0 "$tmp/dv.jnt: joint file: 2 segments, 1 joints, 1 gencoords, 1 functions, 1 warning" \
  "dynsim: warning: $tmp/dv.jnt:24: gencoord q: default_value 120 is outside its range [-90, 90] (used as given)" "$tmp/dv.jnt"
printf 'begindynamicparameters\nonset\noffset\nlevel\nenddynamicparameters\nbeginmuscle m\nbeginpoints\n0 0 0 segment a\n1 0 0 segment b\nendpoints\nmax_force 100\noptimal_fiber_length 0.1\ntendon_slack_length 0.2\nmuscle_model 8\nonset 0.1\noffset 0.2\nlevel 2\nendmuscle\n' >"$tmp/lv.msl"
expect 0 "$tmp/lv.msl: muscle file: 1 muscles, 3 dynamic parameters, 4 functions, 1 warning" \
  "dynsim: warning: $tmp/lv.msl:6: muscle m: pulse level 2 (level) is outside [0, 1]; the excitation is clamped to 1" "$tmp/lv.msl"
printf 'just some text\n' >"$tmp/any.msl"
expect 0 "$tmp/any.msl: muscle file: 0 muscles, 0 dynamic parameters, 0 functions, 4 warnings" \
  "dynsim: warning: $tmp/any.msl:1: unknown keyword 'just' skipped
dynsim: warning: $tmp/any.msl:1: unknown keyword 'some' skipped
dynsim: warning: $tmp/any.msl:1: unknown keyword 'text' skipped
dynsim: warning: $tmp/any.msl: no muscle defined (expected at least one 'beginmuscle')" "$tmp/any.msl"

# errors: file:line: message on stderr, exit 2, good files still reported
expect 2 "" "dynsim: $b/mot_text.mot:6: row 2, column \"q\": expected a finite number, found \"abc\"" \
  $b/mot_text.mot
expect 2 "$g/mot_pipeline2000.mot: motion: 2 rows, 2 columns (hip_flexion knee_flexion)" \
  "dynsim: $b/ktx_long.ktx:6: frame 2: expected 2 numbers on the line, found more (\"3\")
dynsim: $b/params_obsolete.txt:3: obsolete keyword \"output_muscles\": use output_muscle_activations, output_muscle_lengths, output_muscle_forces, ... instead" \
  $b/ktx_long.ktx $g/mot_pipeline2000.mot $b/params_obsolete.txt
expect 2 "" "dynsim: $b/nope.mot: cannot open file: No such file or directory" $b/nope.mot

# format sniffing when the suffix says nothing
cp $g/ktx_order.ktx "$tmp/kinetics.dat"
cp $g/mot_pipeline2000.mot "$tmp/motion.dat"
printf 'hello world\n' >"$tmp/what.dat"
expect 0 "$tmp/kinetics.dat: kinetics: 2 frames, 2 elements, otherdata 0
$tmp/motion.dat: motion: 2 rows, 2 columns (hip_flexion knee_flexion)" "" "$tmp/kinetics.dat" "$tmp/motion.dat"
expect 2 "" "dynsim: $tmp/what.dat: cannot tell the format: expected a .jnt, .msl, .mot, .ktx or params file" \
  "$tmp/what.dat"

# --model: foot_force takes 6 numbers only when the segment foot is known
expect 2 "" "dynsim: $g/ktx_forces.ktx:5: frame 1: expected 3 numbers on the line, found more (\"0\")" \
  $g/ktx_forces.ktx
expect 0 "$g/ktx_forces.ktx: kinetics: 2 frames, 3 elements, otherdata 0" "" --model $g/ktx_model.jnt \
  $g/ktx_forces.ktx
expect 0 "$g/ktx_model.jnt: joint file: 2 segments, 1 joints, 1 gencoords, 1 functions" "" \
  $g/ktx_model.jnt

if [ "$fails" != 0 ]; then
  echo "check.sh: $fails failures"
  exit 1
fi
echo "check.sh: all passed"
