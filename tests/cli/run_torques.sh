#!/usr/bin/env bash
# `dynsim run --apply-torques`: the lab's good check from the command line. The inverse run's own
# torques (100 Hz, quintic-interpolated) drive a muscle-free forward run that must reproduce the
# smoothed kinematics within 0.05 deg over the whole kick (issue 4; measured 0.016 deg), and a
# file without torque columns is an input error (exit 2) that writes nothing.
set -u
cli="$1"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
fails=0
"$cli" run data/params_inverse.txt --out-dir "$tmp" --quiet || { echo "FAIL: inverse run"; exit 1; }
mkdir -p "$tmp/check"
"$cli" run data/params_forward.txt --muscles none --apply-torques "$tmp/inverse.mot" \
  --out-dir "$tmp/check" --quiet || { echo "FAIL: torque-driven run"; exit 1; }
worst=$(python3 scripts/mot_diff.py "$tmp/inverse.mot" "$tmp/check/forward.mot" hip_flexion,knee_flexion | awk '/^worst/{print $2}')
echo "torque-driven forward vs smoothed kinematics: worst $worst deg"
awk -v w="$worst" 'BEGIN{exit !(w <= 0.05)}' || { echo "FAIL: worst $worst deg > 0.05"; fails=$((fails+1)); }
# the rows must cover the whole inverse span (100 frames, 0 .. 0.99 s)
rows=$(sed -n 's/^datarows //p' "$tmp/check/forward.mot")
[ "$rows" = "100" ] || { echo "FAIL: $rows rows, expected 100"; fails=$((fails+1)); }
# no torque columns -> exit 2, message, no output
mkdir -p "$tmp/bad"
"$cli" run data/params_forward.txt --muscles none --apply-torques data/kick.mot --out-dir "$tmp/bad" \
  >/dev/null 2>"$tmp/err"
rc=$?
[ $rc -eq 2 ] || { echo "FAIL: exit $rc for a file without torques, expected 2"; fails=$((fails+1)); }
# the error names the file's column-names line (line 13 of data/kick.mot)
grep -q "data/kick.mot:13: no <gencoord>_torque columns" "$tmp/err" || { echo "FAIL: message: $(cat "$tmp/err")"; fails=$((fails+1)); }
[ -z "$(ls "$tmp/bad")" ] || { echo "FAIL: output left behind: $(ls "$tmp/bad")"; fails=$((fails+1)); }
echo "$((5 - fails)) passed, $fails failed"
[ $fails -eq 0 ]
