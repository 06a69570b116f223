#!/usr/bin/env bash
# run_inverse.sh -- CLI test of 'dynsim run' for the lab's inverse-dynamics params (STYLE T9):
# outputs written into --out-dir, the .mot header byte-identical to docs/formats.md#output-motion,
# the torque columns present; bad data give exit 2 with 'dynsim: file:line: message' on stderr and
# leave no output file behind (tests/io/bad/run_* fixtures, see tests/unit/run_errors_test.c).
# Usage: bash tests/cli/run_inverse.sh path/to/dynsim (run from the repo root, as ctest does).
set -u
cli="$1"
fails=0
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }

mkdir "$tmp/out"
"$cli" run data/params_inverse.txt --out-dir "$tmp/out" >"$tmp/stdout" 2>"$tmp/stderr"
rc=$?
[ "$rc" = 0 ] || fail "inverse run: exit $rc ($(cat "$tmp/stderr"))"
[ ! -s "$tmp/stderr" ] || fail "inverse run: stderr not empty"
grep -q '^dynsim run: inverse dynamics, 100 rows' "$tmp/stdout" || fail "inverse run: summary line"
mot="$tmp/out/inverse.mot"
[ -f "$mot" ] || fail "no inverse.mot in --out-dir"
[ -f "$tmp/out/inverse_out.ktx" ] || fail "no inverse_out.ktx in --out-dir"

# docs/formats.md#output-motion header, byte for byte: the counts from the file itself (names on
# line 13, 100 rows = the 100 frames of inverse.ktx, 0 .. 0.99 s, step 0.01 s, printed with %lf)
if [ -f "$mot" ]; then
  ncol=$(sed -n 13p "$mot" | awk -F'\t' '{ print NF - 1 }') # every name is followed by a TAB
  printf 'name sd_motion\ndatacolumns %s\ndatarows 100\nrange 0.000000 0.990000\ncursor 1.0 1.0 0.0\nkeys m_key\nwrap\nenforce_loops no\nenforce_constraints no\ncalc_derivatives 0.010000\nendheader\n\n' \
    "$ncol" >"$tmp/header"
  head -n 12 "$mot" | cmp -s - "$tmp/header" || { fail "header differs from docs/formats.md#output-motion:"; head -n 12 "$mot" | diff "$tmp/header" - ; }
  names=$(sed -n 13p "$mot")
  case "$names" in
    time$'\t'*) ;;
    *) fail "first column is not time" ;;
  esac
  [ "${names: -1}" = $'\t' ] || fail "column names do not end with a TAB"
  for c in hip_flexion knee_flexion hip_flexion_torque knee_flexion_torque; do
    printf '%s' "$names" | tr '\t' '\n' | grep -qx "$c" || fail "no column $c"
  done
  # 100 data rows of ncol numbers each
  rows=$(tail -n +14 "$mot" | awk -F'\t' -v n="$ncol" 'NF >= n { k++ } END { print k + 0 }')
  [ "$rows" = 100 ] || fail "expected 100 rows of $ncol values, found $rows"
  # the torques are numbers and not all zero (N m)
  tail -n +14 "$mot" | awk -F'\t' -v names="$names" '
    BEGIN { n = split(names, nm, "\t"); for (i = 1; i <= n; i++) if (nm[i] == "knee_flexion_torque") c = i }
    { if ($c + 0 != 0) nz++ } END { exit nz > 0 ? 0 : 1 }' || fail "knee_flexion_torque all zero"
fi

# bad data: exit 2, the exact error line, nothing written
b=tests/io/bad
expect_fail() {
  local params="$1" msg="$2"
  rm -rf "$tmp/bad"
  mkdir "$tmp/bad"
  "$cli" run "$params" --out-dir "$tmp/bad" >"$tmp/stdout" 2>"$tmp/stderr"
  local rc=$?
  [ "$rc" = 2 ] || fail "run $params: exit $rc, expected 2"
  [ "$(cat "$tmp/stderr")" = "$msg" ] || { fail "run $params: stderr"; echo "  got:      $(cat "$tmp/stderr")"; echo "  expected: $msg"; }
  [ ! -s "$tmp/stdout" ] || fail "run $params: stdout not empty"
  [ -z "$(ls -A "$tmp/bad")" ] || fail "run $params: left files behind: $(ls -A "$tmp/bad")"
}
expect_fail $b/run_nan.txt "dynsim: $b/run_nan.ktx:8: frame 3, value 3 (element \"knee_flexion_gcv_10\"): expected a finite number, found \"nan\""
expect_fail $b/run_time.txt "dynsim: $b/run_time.ktx:13: frame 8: expected time > 0.06 (strictly increasing), found 0.05"
expect_fail $b/run_colcount.txt "dynsim: $b/run_colcount.ktx:10: frame 5: expected 3 numbers on the line, found more (\"1.0\")"
expect_fail $b/run_unknown_init.txt "dynsim: $b/run_unknown_init.txt:6: Unknown string (ankle_angle) found in params file: not a keyword, segment, gencoord or muscle of the model"
expect_fail $b/run_nojoint.txt "dynsim: $b/run_nojoint.txt: the params file names no joint_file and no model was given (dynsim run --model FILE.jnt)"
expect_fail $b/run_nokin.txt "dynsim: $b/run_missing.ktx: cannot open file: No such file or directory"

if [ "$fails" != 0 ]; then
  echo "run_inverse.sh: $fails failures"
  exit 1
fi
echo "run_inverse.sh: all passed"
