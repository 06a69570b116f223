#!/usr/bin/env bash
# describe.sh -- CLI test of 'dynsim describe' (STYLE T9): exit codes, exact text output for the
# hand-made arm model, valid JSON whose numbers equal those written in the model files.
# Usage: bash tests/cli/describe.sh path/to/dynsim (run from the repo root, as ctest does).
set -u
cli="$1"
fails=0
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
e=tests/cli/expected

# run CMD...; sets rc, out, err
run() { "$cli" "$@" >"$tmp/out" 2>"$tmp/err"; rc=$?; }

# help and usage errors
run describe --help
[ "$rc" = 0 ] || fail "--help exit $rc"
grep -q '^usage: dynsim describe JNT \[MSL\] \[--json\]$' "$tmp/out" || fail "--help usage line"
grep -q 'degrees (rotational)' "$tmp/out" || fail "--help says degrees"
run describe
[ "$rc" = 1 ] || fail "no args: exit $rc"
[ "$(cat "$tmp/err")" = "dynsim: describe: expected a joint file (see dynsim describe --help)" ] || fail "no args: stderr $(cat "$tmp/err")"
run describe --bogus $e/arm.jnt
[ "$rc" = 1 ] || fail "--bogus: exit $rc"
[ "$(cat "$tmp/err")" = "dynsim: describe: unknown option '--bogus' (see dynsim describe --help)" ] || fail "--bogus: stderr"
run describe $e/arm.jnt $e/arm.msl extra.txt
[ "$rc" = 1 ] || fail "three files: exit $rc"

# a file that does not load: exit 2, the reader's file:line error
run describe tests/io/bad/jnt_undef_segment.jnt
[ "$rc" = 2 ] || fail "bad jnt: exit $rc"
grep -q '^dynsim: tests/io/bad/jnt_undef_segment.jnt:[0-9]*: ' "$tmp/err" || fail "bad jnt: stderr $(cat "$tmp/err")"
[ ! -s "$tmp/out" ] || fail "bad jnt: stdout not empty"
run describe nope.jnt
[ "$rc" = 2 ] || fail "missing jnt: exit $rc"

# exact text for the arm model: every number in describe_arm.txt was checked by hand against
# arm.jnt / arm.msl (mass 1.5, COM 0.25 0 0, inertia 0.002 0.02 0.02, pin about z, swing range
# -90 .. 90 deg default 10, lifter F0 250 N, L0 0.1 m, Ls 0.05 m, pennation 12 deg, vmax 10
# L0/s and muscle model 4 being the built-in defaults, 2 path points)
run describe $e/arm.jnt $e/arm.msl
[ "$rc" = 0 ] || fail "arm: exit $rc"
diff -u $e/describe_arm.txt "$tmp/out" || fail "arm: text differs from $e/describe_arm.txt"
[ ! -s "$tmp/err" ] || fail "arm: stderr not empty"

# JSON: valid, and the kick model's numbers are those of its files
run describe models/kick/kick.jnt models/kick/kick.msl --json
[ "$rc" = 0 ] || fail "kick --json: exit $rc"
python3 -m json.tool "$tmp/out" >/dev/null || fail "kick --json: not valid JSON"
python3 - "$tmp/out" models/kick/kick.jnt models/kick/kick.msl <<'PY' || fail "kick --json content"
import json, re, sys
d = json.load(open(sys.argv[1]))
jnt = open(sys.argv[2]).read()
msl = open(sys.argv[3]).read()
bad = []
def near(a, b, tol=1e-9):
    return abs(a - b) <= tol * max(1.0, abs(b))
# gencoord ranges and defaults, degrees as in the file
for g in d["gencoords"]:
    blk = re.search(r"begingencoord\s+%s\b(.*?)endgencoord" % g["name"], jnt, re.S).group(1)
    lo, hi = sorted(float(x) for x in re.search(r"range\s+(\S+)\s+(\S+)", blk).groups())
    if not (near(g["range_deg"][0], lo) and near(g["range_deg"][1], hi)):
        bad.append("range of %s: %s vs %s %s" % (g["name"], g["range_deg"], lo, hi))
    m = re.search(r"default_value\s+(\S+)", blk)
    if m and not near(g["default_deg"], float(m.group(1))):
        bad.append("default of %s" % g["name"])
# segment masses as in the file
for s in d["segments"]:
    blk = re.search(r"beginsegment\s+%s\b(.*?)endsegment" % s["name"], jnt, re.S).group(1)
    m = re.search(r"\bmass\s+(\S+)", blk)
    if m and not near(s["mass_kg"], float(m.group(1))):
        bad.append("mass of %s: %s vs %s" % (s["name"], s["mass_kg"], m.group(1)))
# muscle names in file order and max forces as in the file
names = re.findall(r"^beginmuscle\s+(\S+)", msl, re.M)
names = [n for n in names if n != "defaultmuscle"]
if [m["name"] for m in d["muscles"]] != names:
    bad.append("muscle order %s vs %s" % ([m["name"] for m in d["muscles"]], names))
for m in d["muscles"]:
    blk = re.search(r"beginmuscle\s+%s\b(.*?)endmuscle" % m["name"], msl, re.S).group(1)
    f = re.search(r"max_force\s+(\S+)", blk)
    if f and not near(m["max_force_N"], float(f.group(1))):
        bad.append("max_force of %s" % m["name"])
# the kick's mobilizers (issue 3): hip pin, knee custom (sliding knee, one coordinate)
kinds = {j["name"]: j["mobilizer"] for j in d["joints"]}
if kinds.get("hip") != "pin" or kinds.get("knee") != "custom":
    bad.append("mobilizers %s" % kinds)
if [g["name"] for g in d["gencoords"]] != ["hip_flexion", "knee_flexion"]:
    bad.append("gencoords")
if bad: print("\n".join(bad))
sys.exit(1 if bad else 0)
PY
# without a muscle file: an empty muscle list, still valid JSON
run describe $e/arm.jnt --json
python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); sys.exit(0 if d["muscles"] == [] and d["muscle_file"] is None and d["segments"][1]["com_m"] == [0.25, 0, 0] else 1)' "$tmp/out" || fail "arm --json"

# a custom joint owning no gencoord whose r3 is a function of another joint's gencoord (elbow
# copies swing, coupled.jnt): the text names what it copies; JSON has "copies"; the pin joint
# and kick's joints (all owning their gencoords or welded/kinematic) carry no "copies"
run describe $e/coupled.jnt
[ "$rc" = 0 ] || fail "coupled: exit $rc"
grep -Eq '^  elbow +upper +fore +custom +- \(copies swing\)$' "$tmp/out" || fail "coupled: elbow line $(grep elbow "$tmp/out")"
grep -Eq '^  shoulder +ground +upper +pin +swing$' "$tmp/out" || fail "coupled: shoulder line"
run describe $e/coupled.jnt --json
python3 -c 'import json,sys; j=json.load(open(sys.argv[1]))["joints"]; sys.exit(0 if j[1]["gencoords"] == [] and j[1]["copies"] == ["swing"] and "copies" not in j[0] else 1)' "$tmp/out" || fail "coupled --json"
run describe models/kick/kick.jnt --json
python3 -c 'import json,sys; j=json.load(open(sys.argv[1]))["joints"]; sys.exit(0 if all("copies" not in x for x in j) else 1)' "$tmp/out" || fail "kick --json: no copies"

if [ "$fails" != 0 ]; then
  echo "describe.sh: $fails failures"
  exit 1
fi
echo "describe.sh: all passed"
