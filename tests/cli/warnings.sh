#!/usr/bin/env bash
# warnings.sh -- CLI test of warnings and --strict over the SIMM-era fixtures of tests/io/compat/
# (issue "every SIMM and Pipeline file loads as SIMM did"), the exit code of a simulation that
# fails on valid input (3), and SIGTERM in the write phase of a run:
#  - check, describe and run print every warning as 'dynsim: warning: file:line: text' on
#    stderr; --strict (anywhere after the subcommand) makes them errors with exit 2 and no
#    output;
#  - run: a short row at frame 50 of inverse.ktx ends the data with a warning naming the line
#    and the counts, and the run covers the 49 frames before it;
#  - plot refuses a repeated column name and takes name#2;
#  - a muscle's initial activation outside [0, 1] warns with the params line (--strict: exit 2);
#    1e308 fails as a simulation (exit 3) with each integrator;
#  - a forward run that leaves a gencoord's range (no restraint) exits 3, writes nothing and
#    still shows the model's warning before its error;
#  - SIGTERM while the run is blocked writing its second output leaves nothing (exit 143).
# Usage: bash tests/cli/warnings.sh path/to/dynsim (run from the repo root, as ctest does).
set -u
cli="$1"
fails=0
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
c=tests/io/compat

# ---- check and describe: the repaired inertia is a warning with file:line
tri="$c/pelvis_triangle.jnt"
"$cli" check "$tri" >"$tmp/out" 2>"$tmp/err"
rc=$?
[ "$rc" = 0 ] || fail "check $tri: exit $rc"
grep -q "^$tri: joint file: 2 segments, 1 joints, 1 gencoords, 1 functions, 1 warning$" "$tmp/out" ||
  fail "check $tri: summary $(cat "$tmp/out")"
grep -q "^dynsim: warning: $tri:13: segment 'pelvis': inertia breaks the triangle inequality (principal moments 0.7153 1.396 2.58 as written)" "$tmp/err" ||
  fail "check $tri: warning $(cat "$tmp/err")"
"$cli" check --strict "$tri" >"$tmp/out" 2>"$tmp/err"
rc=$?
[ "$rc" = 2 ] || fail "check --strict $tri: exit $rc, expected 2"
grep -q "^dynsim: $tri:13: segment 'pelvis'.*(warning; an error under --strict)$" "$tmp/err" ||
  fail "check --strict: message $(cat "$tmp/err")"

"$cli" describe "$tri" >"$tmp/out" 2>"$tmp/err"
rc=$?
[ "$rc" = 0 ] || fail "describe $tri: exit $rc"
grep -q "^dynsim: warning: $tri:13: segment 'pelvis'" "$tmp/err" || fail "describe: no warning"
for pos in before after; do
  if [ $pos = before ]; then "$cli" describe --strict "$tri" >"$tmp/out" 2>"$tmp/err"
  else "$cli" describe "$tri" --strict >"$tmp/out" 2>"$tmp/err"; fi
  rc=$?
  [ "$rc" = 2 ] || fail "describe --strict ($pos): exit $rc, expected 2"
  [ ! -s "$tmp/out" ] || fail "describe --strict ($pos): printed a description"
done

# motion quirks through check: counts and the warning
"$cli" check "$c/few_rows.mot" "$c/extra_rows.mot" "$c/short_frame.ktx" >"$tmp/out" 2>"$tmp/err"
rc=$?
[ "$rc" = 0 ] || fail "check motion quirks: exit $rc ($(cat "$tmp/err"))"
grep -q "^$c/few_rows.mot: motion: 3 rows, 3 columns (time knee hip), 1 warning$" "$tmp/out" ||
  fail "check few_rows.mot: $(cat "$tmp/out")"
grep -q "^dynsim: warning: $c/few_rows.mot:11: row 4 has 2 of 3 values (end of file); the 3 complete rows are used$" "$tmp/err" ||
  fail "check few_rows.mot: warning"
grep -q "^dynsim: warning: $c/extra_rows.mot:11: datarows 3, but 2 more values follow" "$tmp/err" ||
  fail "check extra_rows.mot: warning"
grep -q "^dynsim: warning: $c/short_frame.ktx:8: frame 4 has 1 of 2 numbers" "$tmp/err" ||
  fail "check short_frame.ktx: warning"
"$cli" check --strict "$c/two_plates.mot" >/dev/null 2>"$tmp/err" ||
  fail "check --strict two_plates.mot: repeated names are not a warning ($(cat "$tmp/err"))"

# ---- run: a short row at frame 50 (line 54: 4 header lines) of the lab's inverse.ktx
mkdir "$tmp/inv"
awk 'NR == 54 { print $1; next } { print }' data/inverse.ktx >"$tmp/inv/inverse.ktx"
sed -e "s|^joint_file .*|joint_file $PWD/models/kick/kick.jnt|" data/params_inverse.txt >"$tmp/inv/params.txt"
"$cli" run "$tmp/inv/params.txt" >"$tmp/out" 2>"$tmp/err"
rc=$?
[ "$rc" = 0 ] || fail "run short row: exit $rc ($(cat "$tmp/err"))"
grep -q "^dynsim: warning: $tmp/inv/inverse.ktx:54: frame 50 has 1 of 7 numbers, which ends the data: 49 of frames 100 are used" "$tmp/err" ||
  fail "run short row: warning $(cat "$tmp/err")"
grep -q "^dynsim run: inverse dynamics, 49 rows" "$tmp/out" || fail "run short row: $(cat "$tmp/out")"
# the 49 frames 0 .. 0.48 s: the range line of the output (%lf)
grep -q "^range 0.000000 0.480000$" "$tmp/inv/inverse.mot" || fail "run short row: range"
rm -f "$tmp/inv/inverse.mot" "$tmp/inv/inverse_out.ktx"
"$cli" run "$tmp/inv/params.txt" --strict >"$tmp/out" 2>"$tmp/err"
rc=$?
[ "$rc" = 2 ] || fail "run --strict short row: exit $rc, expected 2"
grep -q "^dynsim: $tmp/inv/inverse.ktx:54: frame 50" "$tmp/err" || fail "run --strict: message $(cat "$tmp/err")"
[ ! -e "$tmp/inv/inverse.mot" ] && [ ! -e "$tmp/inv/inverse_out.ktx" ] || fail "run --strict wrote outputs"
[ -z "$(ls "$tmp/inv" | grep tmp)" ] || fail "run --strict left temporaries"

# the model's warnings reach run too (the repaired inertia, forward run of 0.1 s)
mkdir "$tmp/tri"
printf 'joint_file %s\nend_time 0.1\noutput_motion_file tri.mot\npelvis_tilt 0 0\n' "$PWD/$tri" >"$tmp/tri/params.txt"
"$cli" run "$tmp/tri/params.txt" >"$tmp/out" 2>"$tmp/err"
rc=$?
[ "$rc" = 0 ] || fail "run triangle model: exit $rc ($(cat "$tmp/err"))"
grep -q "^dynsim: warning: $PWD/$tri:13: segment 'pelvis'" "$tmp/err" || fail "run: model warning not printed ($(cat "$tmp/err"))"

# an initial activation outside [0, 1] (docs/formats.md#params-initial-state): used as given,
# with a warning naming the params line; --strict refuses and writes nothing
mkdir "$tmp/act"
sed -e "s|^joint_file .*|joint_file $PWD/models/kick/kick.jnt|" \
    -e "s|^muscle_file .*|muscle_file $PWD/data/kick_guess.msl|" \
    -e "s|^output_kinetics_file .*|output_kinetics_file none|" \
    -e "s|^end_time .*|end_time 0.05|" data/params_forward.txt >"$tmp/act/params.txt"
printf 'rect_fem 1.5\n' >>"$tmp/act/params.txt"
line=$(wc -l <"$tmp/act/params.txt")
"$cli" run "$tmp/act/params.txt" >"$tmp/out" 2>"$tmp/err"
rc=$?
[ "$rc" = 0 ] || fail "run activation 1.5: exit $rc ($(cat "$tmp/err"))"
grep -q "^dynsim: warning: $tmp/act/params.txt:$line: muscle \"rect_fem\": initial activation 1.5 is outside \[0, 1\]; used as given$" "$tmp/err" ||
  fail "run activation 1.5: warning $(cat "$tmp/err")"
[ -e "$tmp/act/forward.mot" ] || fail "run activation 1.5: no output"
rm -f "$tmp/act/forward.mot"
"$cli" run "$tmp/act/params.txt" --strict >"$tmp/out" 2>"$tmp/err"
rc=$?
[ "$rc" = 2 ] || fail "run --strict activation 1.5: exit $rc, expected 2"
[ ! -e "$tmp/act/forward.mot" ] || fail "run --strict activation 1.5 wrote its output"

# an absurd initial activation (1e308): the model cannot be evaluated there, a simulation
# failure (exit 3, the muscle named) with every integrator, not an engine fault (exit 4)
sed -i 's/^rect_fem 1.5$/rect_fem 1e308/' "$tmp/act/params.txt"
for integ in cvode rk_merson cpodes; do
  "$cli" run "$tmp/act/params.txt" --integrator "$integ" >"$tmp/out" 2>"$tmp/err"
  rc=$?
  [ "$rc" = 3 ] || fail "run activation 1e308 ($integ): exit $rc, expected 3 ($(cat "$tmp/err"))"
  grep -q "the simulation failed: muscle rect_fem: non-finite" "$tmp/err" ||
    fail "run activation 1e308 ($integ): message $(cat "$tmp/err")"
  [ ! -e "$tmp/act/forward.mot" ] || fail "run activation 1e308 ($integ) wrote its output"
done

# ---- exit 3: valid input, the simulation fails (pelvis_tilt leaves [-90, 90] deg, no
# restraint: 2000 deg/s from 0 passes 90 deg within 0.1 s whatever gravity does)
mkdir "$tmp/sim"
printf 'joint_file %s\nend_time 1\noutput_motion_file fail.mot\npelvis_tilt 0 2000\n' "$PWD/$tri" >"$tmp/sim/params.txt"
"$cli" run "$tmp/sim/params.txt" >"$tmp/out" 2>"$tmp/err"
rc=$?
[ "$rc" = 3 ] || fail "run leaving the range: exit $rc, expected 3 ($(cat "$tmp/err"))"
grep -q "pelvis_tilt" "$tmp/err" || fail "run leaving the range: the gencoord is not named ($(cat "$tmp/err"))"
[ "$(ls "$tmp/sim")" = params.txt ] || fail "failed run left $(ls "$tmp/sim")"
# the model's warning is shown although the run failed, and before the error
[ "$(grep -c "^dynsim: warning: $PWD/$tri:13: segment 'pelvis'" "$tmp/err")" = 1 ] &&
  [ "$(sed -n 1p "$tmp/err" | cut -c1-16)" = "dynsim: warning:" ] &&
  [ "$(wc -l <"$tmp/err")" = 2 ] ||
  fail "failed run: the model warning, then the error, expected ($(cat "$tmp/err"))"

# ---- plot: a repeated name is ambiguous; name#2 picks the second plate
"$cli" plot "$c/two_plates.mot" --columns ground_force_vy -o "$tmp/p.svg" >/dev/null 2>"$tmp/err"
rc=$?
[ "$rc" = 2 ] || fail "plot repeated name: exit $rc, expected 2"
grep -q "column 'ground_force_vy' appears more than once in $c/two_plates.mot; name one as 'ground_force_vy#1'" "$tmp/err" ||
  fail "plot repeated name: message $(cat "$tmp/err")"
[ ! -e "$tmp/p.svg" ] || fail "plot repeated name: wrote a plot"
if command -v gnuplot >/dev/null; then
  "$cli" plot "$c/two_plates.mot" --columns 'ground_force_vy#2' -o "$tmp/p.svg" >/dev/null 2>"$tmp/err" ||
    fail "plot name#2: $(cat "$tmp/err")"
  [ -s "$tmp/p.svg" ] || fail "plot name#2: no svg"
fi

# ---- SIGTERM in the write phase: the kinetics output is a terminal nobody reads, so the run
# blocks writing it while its motion output exists only as a temporary; SIGTERM must remove
# that temporary and exit 128 + 15. A forward run of 1 s at 0.5 ms writes 2001 rows (about
# 250 kB of kinetics, more than a pty buffers).
if command -v python3 >/dev/null; then
  mkdir "$tmp/sig"
  sed -e "s|^joint_file .*|joint_file $PWD/models/kick/kick.jnt|; s|^muscle_file .*|muscle_file none|" \
      -e "s|^end_time .*|end_time 1|; s|^step_size .*|step_size 0.0005|; /^output_kinetics_file/d" \
      -e "s|^output_motion_file .*|output_motion_file $tmp/sig/forward.mot|" \
      data/params_forward.txt >"$tmp/sig.txt"
  python3 - "$cli" "$tmp/sig.txt" "$tmp/sig" >"$tmp/out" 2>&1 <<'EOF'
import glob, os, pty, signal, subprocess, sys, time
cli, params, outdir = sys.argv[1:4]
master, slave = pty.openpty()
with open(params, "a") as f:
    f.write("output_kinetics_file %s\n" % os.ttyname(slave))
p = subprocess.Popen([cli, "run", params, "--quiet"], stdin=subprocess.DEVNULL,
                     stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
t0 = time.time()
while time.time() - t0 < 300 and p.poll() is None and not glob.glob(outdir + "/*.tmp*"):
    time.sleep(0.01)
time.sleep(0.3)  # blocked on the terminal by now: it holds far less than the kinetics
alive = p.poll() is None
before = sorted(os.listdir(outdir))
p.send_signal(signal.SIGTERM)
rc = p.wait()
print("alive=%d before=%s rc=%d after=%s" % (alive, ",".join(before), rc, ",".join(sorted(os.listdir(outdir)))))
EOF
  grep -q "^alive=1 before=forward.mot.tmp[^,]* rc=143 after=$" "$tmp/out" ||
    fail "SIGTERM in the write phase: $(cat "$tmp/out")"
fi

# ---- a repeated gencoord column is ambiguous wherever one column is needed: animate, and a
# .mot as kinetics input
printf 'name t\ndatacolumns 4\ndatarows 2\nendheader\ntime hip_flexion knee_flexion knee_flexion\n0 0 10 20\n1 5 15 25\n' >"$tmp/dup.mot"
"$cli" animate models/kick/kick.jnt models/kick/kick.msl "$tmp/dup.mot" -o "$tmp/dup.gif" --size 160x180 >/dev/null 2>"$tmp/err"
rc=$?
[ "$rc" = 2 ] || fail "animate, repeated gencoord column: exit $rc, expected 2"
grep -q "column \"knee_flexion\" appears more than once" "$tmp/err" || fail "animate, repeated column: $(cat "$tmp/err")"
[ ! -e "$tmp/dup.gif" ] || fail "animate, repeated column: wrote a gif"
mkdir "$tmp/dupk"
printf 'name k\ndatacolumns 4\nendheader\ntime hip_flexion_gcv knee_flexion_gcv knee_flexion_gcv\n' >"$tmp/dupk/k.mot"
for i in 0 1 2 3 4 5 6 7; do echo "0.0$i $i $((10 + i)) $((20 + i))" >>"$tmp/dupk/k.mot"; done
printf 'joint_file %s\nkinetics_file k.mot\noutput_motion_file out.mot\n' "$PWD/models/kick/kick.jnt" >"$tmp/dupk/params.txt"
"$cli" run "$tmp/dupk/params.txt" >/dev/null 2>"$tmp/err"
rc=$?
[ "$rc" = 2 ] || fail "run, repeated kinetics column: exit $rc, expected 2 ($(cat "$tmp/err"))"
grep -q "knee_flexion_gcv.*duplicates an earlier column" "$tmp/err" || fail "run, repeated kinetics column: $(cat "$tmp/err")"
[ ! -e "$tmp/dupk/out.mot" ] || fail "run, repeated kinetics column: wrote out.mot"

# ---- progress on a terminal: --progress shows it from the start (the default, only after 2 s
# of wall time, depends on this machine's speed), --quiet never
# (not at all when stderr is a file: run_inverse.sh checks that stderr stays empty)
if command -v python3 >/dev/null; then
  sed -e "s|^joint_file .*|joint_file $PWD/models/kick/kick.jnt|; s|^muscle_file .*|muscle_file none|" \
      -e "s|^end_time .*|end_time 4|; s|^step_size .*|step_size 0.0005|; /^output_kinetics_file/d" \
      -e "s|^output_motion_file .*|output_motion_file $tmp/prog.mot|" \
      data/params_forward.txt >"$tmp/prog.txt"
  python3 - "$cli" "$tmp/prog.txt" >"$tmp/out" 2>&1 <<'EOF'
import os, pty, subprocess, sys
cli, params = sys.argv[1:3]
for extra in (["--progress"], ["--quiet"]):
    master, slave = pty.openpty()
    p = subprocess.Popen([cli, "run", params] + extra, stdin=subprocess.DEVNULL,
                         stdout=subprocess.DEVNULL, stderr=slave)
    os.close(slave)
    text = b""
    while True:
        try:
            chunk = os.read(master, 4096)
        except OSError:
            break
        if not chunk:
            break
        text += chunk
    rc = p.wait()
    shown = b"\rdynsim run: forward" in text and b"writing  100.0 %" in text
    print("%s rc=%d progress=%d" % ("quiet" if "--quiet" in extra else "plain", rc, shown))
EOF
  grep -q "^plain rc=0 progress=1$" "$tmp/out" || fail "progress on a terminal: $(cat "$tmp/out")"
  grep -q "^quiet rc=0 progress=0$" "$tmp/out" || fail "--quiet progress: $(cat "$tmp/out")"
fi

[ "$fails" = 0 ] && echo "warnings.sh: all checks passed"
exit $((fails > 0))
