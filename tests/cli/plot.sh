#!/usr/bin/env bash
# plot.sh -- CLI test of 'dynsim plot' (STYLE T9): every preset writes a file of the requested
# format (PNG signature, SVG root element, PDF header) of non-trivial size; overlays and mixed
# units work; errors exit with the documented code and message; an input is never overwritten.
# Usage: bash tests/cli/plot.sh path/to/dynsim (run from the repo root, as ctest does).
set -u
cli="$1"
fails=0
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
command -v gnuplot >/dev/null || { echo "skipped: gnuplot (Debian gnuplot-nox) is not installed"; exit 77; }

# inputs: an inverse run of the lab data and a forward run of the nominal excitations, both
# written into the temp dir (absolute paths from the repo root, where ctest runs us)
cat >"$tmp/inv.txt" <<EOF
joint_file $PWD/models/kick/kick.jnt
kinetics_file $PWD/data/inverse.ktx
output_motion_file inverse.mot
output_kinetics_file inverse_out.ktx
start_time 0.0
end_time 0.99
step_size 0.01
output_gencoord_values yes
output_joint_torques yes
output_joint_reaction_forces yes
EOF
cat >"$tmp/fwd.txt" <<EOF
joint_file $PWD/models/kick/kick.jnt
muscle_file $PWD/data/kick_nominal.msl
kinetics_file none
output_motion_file forward.mot
start_time 0.0
end_time 1.0
step_size 0.01
output_gencoord_values yes
output_muscle_activations yes
output_muscle_forces yes
output_joint_reaction_forces yes
hip_flexion -25.0 0.0
knee_flexion 100.0 0.0
EOF
"$cli" run "$tmp/inv.txt" --quiet || fail "inverse run"
"$cli" run "$tmp/fwd.txt" --quiet || fail "forward run"
inv="$tmp/inverse.mot"
fwd="$tmp/forward.mot"

# check_format FILE png|svg|pdf: signature bytes and a size that an axes-only plot does not
# reach. Measured with gnuplot 5.4 on the kick outputs: an empty 1000x400 frame is 7.2 kB (PNG),
# 8.5 kB (SVG), 5.4 kB (PDF); the smallest preset plot is 40 kB, 19.8 kB, 10.9 kB. The limits
# 14 / 14 / 8 kB sit between the two with margin on both sides.
check_format() {
  local f="$1" kind="$2" size
  [ -f "$f" ] || { fail "$f not written"; return; }
  size=$(stat -c %s "$f")
  case "$kind" in
    png) [ "$(head -c 8 "$f" | od -An -tx1 | tr -d ' \n')" = "89504e470d0a1a0a" ] || fail "$f: not a PNG"
         [ "$size" -gt 14000 ] || fail "$f: only $size bytes" ;;
    svg) grep -q "<svg" "$f" || fail "$f: no <svg element"
         [ "$size" -gt 14000 ] || fail "$f: only $size bytes" ;;
    pdf) [ "$(head -c 5 "$f")" = "%PDF-" ] || fail "$f: not a PDF"
         [ "$size" -gt 8000 ] || fail "$f: only $size bytes" ;;
  esac
}

# help
"$cli" plot --help >"$tmp/out" 2>&1 || fail "--help exit"
grep -q '^usage: dynsim plot FILE.mot|FILE.ktx' "$tmp/out" || fail "--help text"

# every preset, every format
for p in angles torques forces activations reactions; do
  src="$fwd"; [ "$p" = torques ] && src="$inv"
  for k in png svg pdf; do
    "$cli" plot "$src" --preset "$p" -o "$tmp/$p.$k" >"$tmp/out" 2>&1 || { fail "preset $p $k: $(cat "$tmp/out")"; continue; }
    check_format "$tmp/$p.$k" "$k"
  done
done
# defaults: inverse output -> torques, forward -> angles; default name <input>.png
"$cli" plot "$inv" >/dev/null 2>&1 || fail "default plot of inverse.mot"
check_format "$tmp/inverse.png" png
# overlay of two files and mixed units (torques + angles: two panels), a .ktx input
"$cli" plot "$fwd" data/kick.mot -o "$tmp/overlay.png" >/dev/null 2>&1 || fail "overlay"
check_format "$tmp/overlay.png" png
"$cli" plot "$inv" --columns hip_flexion_torque,knee_flexion_torque,hip_flexion,knee_flexion \
  --mark-peaks -o "$tmp/mixed.svg" >/dev/null 2>&1 || fail "mixed units"
check_format "$tmp/mixed.svg" svg
# two panels -> two y labels with the units of the column names
grep -q "joint moment (N m)" "$tmp/mixed.svg" || fail "mixed.svg: no 'joint moment (N m)' axis"
grep -q "joint angle (deg)" "$tmp/mixed.svg" || fail "mixed.svg: no 'joint angle (deg)' axis"
"$cli" plot "$tmp/inverse_out.ktx" --columns hip_flexion,knee_flexion -o "$tmp/ktx.png" >/dev/null 2>&1 || fail "ktx input"
check_format "$tmp/ktx.png" png

# errors
"$cli" plot "$inv" --columns hip_flexion,nope -o "$tmp/x.png" >"$tmp/out" 2>"$tmp/err"
rc=$?
[ $rc = 2 ] || fail "unknown column: exit $rc, expected 2"
grep -qx "dynsim: plot: unknown column 'nope'" "$tmp/err" || fail "unknown column message: $(head -1 "$tmp/err")"
grep -q "available columns:" "$tmp/err" || fail "unknown column: no list of available columns"
grep -q " hip_flexion_torque " "$tmp/err" || fail "unknown column: list lacks hip_flexion_torque"
[ ! -e "$tmp/x.png" ] || fail "unknown column: output written anyway"
"$cli" plot "$inv" --preset forces -o "$tmp/x.png" >/dev/null 2>"$tmp/err"
rc=$?
[ $rc = 2 ] || fail "preset without columns: exit $rc, expected 2"
grep -q "preset 'forces' found no <muscle>_frc columns" "$tmp/err" || fail "preset message: $(head -1 "$tmp/err")"
"$cli" plot "$inv" -o "$tmp/x.jpg" >/dev/null 2>"$tmp/err"
rc=$?
[ $rc = 1 ] || fail "bad extension: exit $rc, expected 1"
"$cli" plot "$inv" --preset bogus >/dev/null 2>&1
[ $? = 1 ] || fail "bad preset: expected exit 1"
"$cli" plot "$tmp/missing.mot" -o "$tmp/x.png" >/dev/null 2>"$tmp/err"
rc=$?
[ $rc = 2 ] || fail "missing file: exit $rc, expected 2"
# never overwrite an input: ask for the input itself as output (it keeps its bytes)
cp "$inv" "$tmp/copy.svg"
before=$(md5sum <"$tmp/copy.svg")
"$cli" plot "$tmp/copy.svg" -o "$tmp/copy.svg" >/dev/null 2>"$tmp/err"
rc=$?
[ $rc = 2 ] || fail "output = input: exit $rc, expected 2"
[ "$(md5sum <"$tmp/copy.svg")" = "$before" ] || fail "output = input: the input changed"
# no temporary files left behind next to the outputs
ls -a "$tmp" | grep -q '\.tmp' && fail "temporary output left in $tmp: $(ls -a "$tmp" | grep '\.tmp')"

[ $fails = 0 ] && echo "plot.sh: all checks passed"
exit $((fails > 0))
