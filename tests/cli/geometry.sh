#!/usr/bin/env bash
# geometry.sh -- CLI test of 'dynsim geometry' (STYLE T9): exit codes and messages for bad
# --at lists, the exact text and JSON for the hand-checkable arm model, the JSON form of issue 3
# for the kick, and r = -dL/dq against central differences of the CLI's own lengths.
# Usage: bash tests/cli/geometry.sh path/to/dynsim (run from the repo root, as ctest does).
set -u
cli="$1"
fails=0
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
e=tests/cli/expected
J=models/kick/kick.jnt
M=models/kick/kick.msl
run() { "$cli" "$@" >"$tmp/out" 2>"$tmp/err"; rc=$?; }
# expect CODE STDERR ARGS...: exit code and the exact stderr, empty stdout
expect_err() {
  local code="$1" err="$2"
  shift 2
  run geometry "$@"
  [ "$rc" = "$code" ] || fail "geometry $*: exit $rc, expected $code"
  [ "$(cat "$tmp/err")" = "$err" ] || fail "geometry $*: stderr '$(cat "$tmp/err")', expected '$err'"
  [ ! -s "$tmp/out" ] || fail "geometry $*: stdout not empty"
}

run geometry --help
[ "$rc" = 0 ] || fail "--help exit $rc"
grep -q 'not given take their default_value' "$tmp/out" || fail "--help: defaults for omitted gencoords"
grep -q 'VALUE in degrees' "$tmp/out" || fail "--help: degrees"

expect_err 1 "dynsim: geometry: expected a joint file and a muscle file (see dynsim geometry --help)" $J
expect_err 1 "dynsim: geometry: --at: unknown gencoord 'hip' (the model has: hip_flexion, knee_flexion)" \
  $J $M --at hip=10
expect_err 1 "dynsim: geometry: --at: hip_flexion: expected a number, found '1O'" $J $M --at hip_flexion=1O
expect_err 1 "dynsim: geometry: --at: knee_flexion: expected a number, found ''" $J $M --at hip_flexion=0,knee_flexion=
expect_err 1 "dynsim: geometry: --at: expected NAME=VALUE, found 'hip_flexion'" $J $M --at hip_flexion
expect_err 1 "dynsim: geometry: --at: empty entry in 'hip_flexion=1,,knee_flexion=2'" $J $M --at hip_flexion=1,,knee_flexion=2
expect_err 1 "dynsim: geometry: --at needs NAME=VALUE[,NAME=VALUE...] (see dynsim geometry --help)" $J $M --at
expect_err 1 "dynsim: geometry: unknown option '--pose' (see dynsim geometry --help)" $J $M --pose x
run geometry $J nope.msl --at hip_flexion=0
[ "$rc" = 2 ] || fail "missing msl: exit $rc"
grep -q '^dynsim: nope.msl: ' "$tmp/err" || fail "missing msl: stderr $(cat "$tmp/err")"

# the arm (arm.msl): L = sqrt(a^2 + b^2 - 2ab sin q), r = ab cos q / L, a = 0.1, b = 0.2 m.
# q = 30 deg: L = sqrt(0.03) = 0.1732050808 m, r = 0.1 m (by hand, in arm.msl's comment)
run geometry $e/arm.jnt $e/arm.msl --at swing=30
[ "$rc" = 0 ] || fail "arm: exit $rc"
diff -u $e/geometry_arm.txt "$tmp/out" || fail "arm text differs from $e/geometry_arm.txt"
run geometry $e/arm.jnt $e/arm.msl --at swing=30 --json
python3 - "$tmp/out" <<'PY' || fail "arm --json"
import json, math, sys
d = json.load(open(sys.argv[1]))
L, r = d["muscles"]["lifter"]["length"], d["muscles"]["lifter"]["moment_arm"]["swing"]
# %.10g output: 1e-9 m covers the printed digits
ok = d["pose"] == {"swing": 30} and abs(L - math.sqrt(0.03)) < 1e-9 and abs(r - 0.1) < 1e-9
sys.exit(0 if ok else 1)
PY
# omitted gencoord: the default_value of arm.jnt (10 deg): L = sqrt(0.05 - 0.04 sin 10 deg)
run geometry $e/arm.jnt $e/arm.msl --json
python3 - "$tmp/out" <<'PY' || fail "arm default pose"
import json, math, sys
d = json.load(open(sys.argv[1]))
q = math.radians(10)
L = math.sqrt(0.05 - 0.04 * math.sin(q))
ok = d["pose"] == {"swing": 10} and abs(d["muscles"]["lifter"]["length"] - L) < 1e-9
sys.exit(0 if ok else 1)
PY

# the kick: the exact JSON form of issue 3, and the physics signs it states
run geometry $J $M --at hip_flexion=20,knee_flexion=60 --json
[ "$rc" = 0 ] || fail "kick --json: exit $rc"
python3 -m json.tool "$tmp/out" >/dev/null || fail "kick --json: not valid JSON"
python3 - "$tmp/out" <<'PY' || fail "kick --json form"
import json, sys
d = json.load(open(sys.argv[1]))
bad = []
if set(d) != {"pose", "muscles"}: bad.append("top-level keys %s" % list(d))
if d["pose"] != {"hip_flexion": 20, "knee_flexion": 60}: bad.append("pose %s" % d["pose"])
for name in ("rect_fem", "glut_max2", "med_gas"):
    m = d["muscles"].get(name)
    if m is None or set(m) != {"length", "moment_arm"} or set(m["moment_arm"]) != {"hip_flexion", "knee_flexion"}:
        bad.append("muscle %s: %s" % (name, m))
rf = d["muscles"]["rect_fem"]
# rect_fem flexes the hip and extends the knee: r_hip > 0, r_knee < 0 (issue 3)
if not (rf["moment_arm"]["hip_flexion"] > 0 and rf["moment_arm"]["knee_flexion"] < 0): bad.append("rect_fem signs")
# glut_max2 extends the hip and does not cross the knee
gm = d["muscles"]["glut_max2"]["moment_arm"]
if not (gm["hip_flexion"] < 0 and gm["knee_flexion"] == 0): bad.append("glut_max2 %s" % gm)
# lengths are physiological (0.1 .. 1 m)
for n, m in d["muscles"].items():
    if not (0.1 < m["length"] < 1.0): bad.append("length of %s" % n)
if bad: print("\n".join(bad))
sys.exit(1 if bad else 0)
PY

# r = -dL/dq by central differences of the CLI's own lengths: dq = 0.5 deg = 8.7e-3 rad;
# truncation ~ dq^2 |L'''| / 6 (measured worst 1.8e-6 m), printing (%.10g on L ~ 0.4 m) ~ 1e-10 / dq = 1e-8 m:
# tolerance 1e-5 m. A degree/radian slip (factor 57) or a sign error fails by far.
add() { awk -v a="$1" -v b="$2" 'BEGIN { print a + b }'; }
for pose in "20 60" "-10 5" "45 100"; do
  set -- $pose
  h=$1; k=$2
  for args in "$h $k" "$(add $h 0.5) $k" "$(add $h -0.5) $k" "$h $(add $k 0.5)" "$h $(add $k -0.5)"; do
    set -- $args
    "$cli" geometry $J $M --at hip_flexion=$1,knee_flexion=$2 --json
  done >"$tmp/fd" 2>&1
  python3 - "$tmp/fd" <<'PY' || fail "finite differences at $pose"
import json, math, sys
txt = open(sys.argv[1]).read()
docs, dec, i = [], json.JSONDecoder(), 0
while i < len(txt):
    if txt[i].isspace(): i += 1; continue
    o, i = dec.raw_decode(txt, i); docs.append(o)
c, hp, hm, kp, km = docs
dq = math.radians(0.5)
worst = 0
for n, m in c["muscles"].items():
    for q, p, mi in (("hip_flexion", hp, hm), ("knee_flexion", kp, km)):
        fd = -(p["muscles"][n]["length"] - mi["muscles"][n]["length"]) / (2 * dq)
        worst = max(worst, abs(fd - m["moment_arm"][q]))
print("worst |r - (-dL/dq)| = %.2e m" % worst, file=sys.stderr)
sys.exit(0 if worst <= 1e-5 else 1)
PY
done

if [ "$fails" != 0 ]; then
  echo "geometry.sh: $fails failures"
  exit 1
fi
echo "geometry.sh: all passed"
