#!/usr/bin/env bash
# wrap.sh -- CLI test of wrap objects (issue 14, docs/formats.md#wrap-objects): `describe` lists
# each muscle's wrap objects and marks those wrapping at the default pose; `geometry --json`
# gives the tangent points, checked against the hand geometry of a string from a point to a
# sphere; a muscle naming an unknown wrap object is refused with file:line and exit 2.
# Usage: bash tests/cli/wrap.sh path/to/dynsim (run from the repo root, as ctest does).
set -u
cli="$1"
fails=0
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
f=tests/model/fixtures
run() { "$cli" "$@" >"$tmp/out" 2>"$tmp/err"; rc=$?; }

run describe $f/wraplimb.jnt $f/wraplimb.msl
[ "$rc" = 0 ] || fail "describe exit $rc: $(cat "$tmp/err")"
grep -q '^wrap objects per muscle (\* = wrapping at the default pose):$' "$tmp/out" ||
  fail "describe: no wrap section"
grep -q '^  vasti        kneefront patsphere\*$' "$tmp/out" || fail "describe: vasti line"
grep -q '^  triceps      elbowcyl$' "$tmp/out" || fail "describe: triceps line"
run describe $f/wraplimb.jnt $f/wraplimb.msl --json
grep -q '"wraps": \[{"object": "humhead", "wrapping_at_default_pose": true}\]' "$tmp/out" ||
  fail "describe --json: deltoid wraps"
# the kick model has no wrap objects: no wrap section, no "wraps" key
run describe models/kick/kick.jnt models/kick/kick.msl
grep -q 'wrap objects' "$tmp/out" && fail "describe kick: wrap section"

# deltoid: from P = (0, 0.06, 0) in the ground over the sphere R = 0.03 at the origin. Its
# first tangent point T1 lies on the sphere with T1.(T1 - P) = 0, so T1.P = R^2: T1_y =
# R^2 / 0.06 = 0.015, and |T1| = R (1e-9: the JSON's 10 digits).
run geometry $f/wraplimb.jnt $f/wraplimb.msl --json
[ "$rc" = 0 ] || fail "geometry exit $rc: $(cat "$tmp/err")"
t1=$(grep '"deltoid"' "$tmp/out" | sed 's/.*"tangent_points_m": \[\[\([^]]*\)\].*/\1/')
echo "$t1" | awk -F', ' '{ r = sqrt($1*$1 + $2*$2 + $3*$3); d = $2 - 0.015;
  if (d < 0) d = -d; e = r - 0.03; if (e < 0) e = -e; exit !(d < 1e-9 && e < 1e-9) }' ||
  fail "geometry: deltoid T1 = ($t1) not on the sphere at y = 0.015"
grep '"triceps"' "$tmp/out" | grep -q '"wraps": \[{"object": "elbowcyl", "wrapping": false}\]' ||
  fail "geometry: triceps not wrapping at the default pose"

# bad input: unknown wrap object -> file:line, exit 2
run describe tests/unit/fixtures/bad_models/two_link.jnt tests/unit/fixtures/bad_models/wrap_used.msl
[ "$rc" = 2 ] || fail "unknown wrap object: exit $rc"
grep -q 'wrap_used.msl:10: .*expected a wrap object of the joint file' "$tmp/err" ||
  fail "unknown wrap object: stderr $(cat "$tmp/err")"

if [ "$fails" -gt 0 ]; then
  echo "wrap.sh: $fails failures"
  exit 1
fi
echo "wrap.sh: all passed"
