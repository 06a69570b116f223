#!/usr/bin/env bash
# animate.sh -- CLI test of 'dynsim animate' (STYLE T9), headless: the GIF header, the frame
# count (one per motion row, or --fps resampling), the frame size, and a pixel-level check that
# the leg moves between the first and the last frame (against a motion that does not move);
# .mp4 without ffmpeg fails with a clear message; usage and input errors.
# Usage: bash tests/cli/animate.sh path/to/dynsim (run from the repo root, as ctest does).
set -u
cli="$1"
fails=0
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
for tool in identify compare; do
  command -v $tool >/dev/null || { echo "skipped: $tool (Debian imagemagick) is not installed"; exit 77; }
done

jnt="$PWD/models/kick/kick.jnt"
msl="$PWD/data/kick_nominal.msl"
# the motion: a forward run of the nominal excitations (101 rows, 0 .. 1 s), with activations
cat >"$tmp/fwd.txt" <<EOF
joint_file $jnt
muscle_file $msl
kinetics_file none
output_motion_file forward.mot
start_time 0.0
end_time 1.0
step_size 0.01
output_gencoord_values yes
output_muscle_activations yes
output_muscle_forces yes
hip_flexion -25.0 0.0
knee_flexion 100.0 0.0
EOF
"$cli" run "$tmp/fwd.txt" --quiet || fail "forward run"
mot="$tmp/forward.mot"
rows=$(awk '/^endheader/{h=1; next} h && NF && $1 ~ /^[-0-9.]/ {n++} END{print n}' "$mot")
[ "$rows" = 101 ] || fail "forward.mot has $rows rows, expected 101"
# a motion that stands still (same angles in both rows): the negative control of the pixel check
printf 'name still\ndatacolumns 3\ndatarows 2\nrange 0 1\nendheader\ntime\thip_flexion\tknee_flexion\n0\t30\t60\n1\t30\t60\n' >"$tmp/still.mot"

# --help
"$cli" animate --help >"$tmp/out" 2>&1 || fail "--help exit"
grep -q '^usage: dynsim animate JNT MSL MOTION.mot -o kick.gif|kick.mp4' "$tmp/out" || fail "--help text"

# GIF, one frame per row, with a ghost and the PNG frames
mkdir "$tmp/frames"
"$cli" animate "$jnt" "$msl" "$mot" -o "$tmp/kick.gif" --ghost data/kick.mot --size 320x360 \
  --frames-png "$tmp/frames" >"$tmp/out" 2>&1 || fail "animate: $(cat "$tmp/out")"
[ "$(head -c 6 "$tmp/kick.gif")" = "GIF89a" ] || fail "kick.gif: no GIF89a header"
n=$(identify "$tmp/kick.gif" | wc -l)
[ "$n" = "$rows" ] || fail "kick.gif: $n frames, expected $rows (one per motion row)"
dims=$(identify -format '%w %h\n' "$tmp/kick.gif" | sort -u)
[ "$dims" = "320 360" ] || fail "kick.gif: frame sizes '$dims', expected '320 360'"
[ "$(ls "$tmp/frames" | wc -l)" = "$rows" ] || fail "--frames-png: $(ls "$tmp/frames" | wc -l) files"
grep -q "muscles coloured by activation" "$tmp/out" || fail "activation columns not used: $(cat "$tmp/out")"

# pixel check: number of differing pixels (-metric AE; fuzz 10 % ignores quantization shades)
diffpx() { compare -metric AE -fuzz 10% "$1" "$2" null: 2>&1 | awk '{print int($1)}'; }
last=$(printf 'frame_%04d.png' $((rows - 1)))
moved=$(diffpx "$tmp/frames/frame_0000.png" "$tmp/frames/$last")
gifmoved=$(diffpx "$tmp/kick.gif[0]" "$tmp/kick.gif[$((rows - 1))]")
"$cli" animate "$jnt" "$msl" "$tmp/still.mot" -o "$tmp/still.gif" --size 320x360 --quiet || fail "still motion"
still=$(diffpx "$tmp/still.gif[0]" "$tmp/still.gif[1]")
# Only the time stamp changes in the still motion (a few hundred pixels of text); the kick
# swings the hip by about 95 deg and the knee by about 90 deg, which moves thousands of
# pixels of bone and muscle even at 320x360. Require the kick to differ by 2000 px and by 5x
# the still control, which only a moving leg can do.
[ "${still:-0}" -lt 1000 ] || fail "still motion: $still pixels differ between its frames (time stamp only expected)"
[ "${moved:-0}" -gt 2000 ] && [ "${moved:-0}" -gt $((5 * ${still:-0})) ] ||
  fail "PNG frames: first and last differ by ${moved:-?} px (still: $still), the leg does not move"
[ "${gifmoved:-0}" -gt 2000 ] || fail "GIF frames: first and last differ by ${gifmoved:-?} px"

# --fps resampling: 1 s at 25 fps -> 26 frames
"$cli" animate "$jnt" "$msl" "$mot" -o "$tmp/fps.gif" --fps 25 --size 200x200 --quiet || fail "--fps 25"
n=$(identify "$tmp/fps.gif" | wc -l)
[ "$n" = 26 ] || fail "--fps 25: $n frames, expected 26"
# delay of 1/25 s = 4 hundredths
[ "$(identify -format '%T\n' "$tmp/fps.gif" | sort -u)" = 4 ] || fail "--fps 25: delay is not 4 cs"

# mp4: ffmpeg when present, otherwise a clear error (exit 4) and no output
if command -v ffmpeg >/dev/null; then
  "$cli" animate "$jnt" "$msl" "$mot" -o "$tmp/kick.mp4" --size 320x360 --quiet || fail "mp4"
  [ "$(head -c 8 "$tmp/kick.mp4" | tail -c 4)" = "ftyp" ] || fail "kick.mp4: no ftyp box"
else
  "$cli" animate "$jnt" "$msl" "$mot" -o "$tmp/kick.mp4" >/dev/null 2>"$tmp/err"
  rc=$?
  [ $rc = 4 ] || fail "mp4 without ffmpeg: exit $rc, expected 4"
  grep -q "needs ffmpeg, which is not on PATH: write a .gif instead" "$tmp/err" || fail "mp4 message: $(cat "$tmp/err")"
  [ ! -e "$tmp/kick.mp4" ] || fail "mp4 without ffmpeg: a file was left"
fi

# wrap objects are drawn: the ring of tests/model/fixtures/wrapring in its outline colour
# (rgb 64 115 191), against the same model with the wrap object taken out (the count of
# outline-coloured pixels must grow by the ring's outline; shades of muscles and text match
# both, e.g. the colour key; at 600x640 the ring adds about 100)
wj="$PWD/tests/model/fixtures/wrapring.jnt"
wm="$PWD/tests/model/fixtures/wrapring.msl"
sed '/^beginwrapobject/,/^endwrapobject/d' "$wj" >"$tmp/nowrap.jnt"
grep -v '^wrapobject' "$wm" >"$tmp/nowrap.msl"
printf 'name r\ndatacolumns 3\ndatarows 1\nendheader\ntime\tq1\tq2\n0\t0\t60\n' >"$tmp/ring.mot"
mkdir "$tmp/rw" "$tmp/rn"
"$cli" animate "$wj" "$wm" "$tmp/ring.mot" -o "$tmp/rw.gif" --size 600x640 --quiet \
  --frames-png "$tmp/rw" || fail "animate wrapring"
"$cli" animate "$tmp/nowrap.jnt" "$tmp/nowrap.msl" "$tmp/ring.mot" -o "$tmp/rn.gif" \
  --size 600x640 --quiet --frames-png "$tmp/rn" || fail "animate wrapring without the ring"
blue() { convert "$1" -fuzz 6% -fill black -opaque "rgb(64,115,191)" -fill white +opaque black \
  -negate -format "%[fx:int(mean*w*h+0.5)]" info:; }
bw=$(blue "$tmp/rw/frame_0000.png"); bn=$(blue "$tmp/rn/frame_0000.png")
echo "wrap outline: $bw outline-coloured pixels with the ring, $bn without"
[ $((bw - bn)) -gt 50 ] || fail "wrap outline: $bw outline pixels with the ring, $bn without"

# errors
"$cli" animate "$jnt" "$msl" "$mot" >/dev/null 2>"$tmp/err"
[ $? = 1 ] || fail "missing -o: expected exit 1"
"$cli" animate "$jnt" "$msl" "$mot" -o "$tmp/x.png" >/dev/null 2>&1
[ $? = 1 ] || fail "bad extension: expected exit 1"
printf 'name x\ndatacolumns 2\ndatarows 1\nrange 0 0\nendheader\ntime\tfoo\n0\t1\n' >"$tmp/nocoord.mot"
"$cli" animate "$jnt" "$msl" "$tmp/nocoord.mot" -o "$tmp/x.gif" >/dev/null 2>"$tmp/err"
rc=$?
[ $rc = 2 ] || fail "motion without gencoords: exit $rc, expected 2"
grep -q "expected a column for at least one gencoord of the model, found none" "$tmp/err" || fail "no-gencoord message: $(cat "$tmp/err")"
[ ! -e "$tmp/x.gif" ] || fail "failed run left x.gif"
ls -a "$tmp" | grep -q '\.tmp' && fail "temporary output left: $(ls -a "$tmp" | grep '\.tmp')"

[ $fails = 0 ] && echo "animate.sh: all checks passed (moved $moved px, still $still px)"
exit $((fails > 0))
