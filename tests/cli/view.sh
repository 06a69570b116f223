#!/usr/bin/env bash
# view.sh -- CLI test of 'dynsim view' (STYLE T9): without DISPLAY a clear message and exit 2
# (no Visualizer is constructed); under Xvfb the Simbody visualizer window shows the leg,
# checked on a screenshot of the X root window (white window background, muscle-red and bone
# pixels present). Skips, saying why, when Xvfb, ImageMagick or the visualizer are missing.
# Usage: bash tests/cli/view.sh path/to/dynsim (run from the repo root, as ctest does).
set -u
cli="$1"
fails=0
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }

jnt="$PWD/models/kick/kick.jnt"
msl="$PWD/data/kick_nominal.msl"
mot="$PWD/data/kick.mot"

"$cli" view --help >"$tmp/out" 2>&1 || fail "--help exit"
grep -q '^usage: dynsim view JNT MSL MOTION.mot' "$tmp/out" || fail "--help text"
"$cli" view "$jnt" "$msl" >/dev/null 2>&1
[ $? = 1 ] || fail "missing MOTION: expected exit 1"

# no display: exit 2 and the message, before anything is loaded or started
env -u DISPLAY "$cli" view "$jnt" "$msl" "$mot" >"$tmp/out" 2>"$tmp/err"
rc=$?
[ $rc = 2 ] || fail "no DISPLAY: exit $rc, expected 2"
grep -qx "dynsim: view: no display (DISPLAY is not set); use 'dynsim animate JNT MSL MOT -o kick.gif' for a headless animation" "$tmp/err" ||
  fail "no DISPLAY message: $(cat "$tmp/err")"

# 77: ctest's SKIP_RETURN_CODE (tests/CMakeLists.txt), when the checks above all passed
skip() { [ $fails = 0 ] && { echo "skipped: $*"; exit 77; }; exit 1; }
for tool in xvfb-run import stream python3; do
  command -v $tool >/dev/null || skip "the Xvfb screenshot part needs $tool (Debian xvfb, imagemagick, python3)"
done
ls /usr/lib/*/simbody/libexec/simbody-visualizer >/dev/null 2>&1 || command -v simbody-visualizer >/dev/null ||
  skip "simbody-visualizer (libsimbody-dev) is not installed"

# under Xvfb: play the kick 8x slower (8 s), screenshot the root window after 2 s and 4 s
# (the visualizer starts in a second process, with software OpenGL)
export cli jnt msl mot tmp
under_xvfb() {
  rm -f "$tmp/view.rc" "$tmp"/*.png
  timeout 120 xvfb-run -a -s "-screen 0 1024x768x24" bash -c '
    "$cli" view "$jnt" "$msl" "$mot" --slowdown 8 >"$tmp/view.out" 2>&1 & p=$!
    import -window root "$tmp/blank.png" 2>/dev/null
    sleep 2; import -window root "$tmp/shot1.png"
    sleep 2; import -window root "$tmp/shot2.png"
    wait $p; echo $? >"$tmp/view.rc"' >/dev/null 2>&1
}
under_xvfb
# once seen on a loaded machine (the sanitizer stage, two tests at a time): the visualizer's
# freeglut could not open the display xvfb-run had just started. That is the X server's start,
# not dynsim: run it once more, and say so; any other failure counts at once.
if [ "$(cat "$tmp/view.rc" 2>/dev/null)" != 0 ] && grep -q "failed to open display" "$tmp/view.out"; then
  echo "view.sh: the visualizer could not open Xvfb's display ($(head -1 "$tmp/view.out")); once more"
  sleep 2
  under_xvfb
fi
[ -f "$tmp/view.rc" ] || fail "view under Xvfb did not finish within 120 s"
[ "$(cat "$tmp/view.rc" 2>/dev/null)" = 0 ] || fail "view under Xvfb: exit $(cat "$tmp/view.rc" 2>/dev/null): $(cat "$tmp/view.out")"

# pixel classes of a screenshot: white background, muscle red (kick.mot has no activation
# columns, so muscles get the neutral (0.65, 0.12, 0.12)), bone grey (0.45, 0.42, 0.38); the limits are loose because the renderer
# shades lines. The window is 800x600 (480000 px): white must cover more than 100000 px, and
# the leg, about 0.9 m of bone and 7 muscle lines at ~400 px/m, gives hundreds of pixels of
# each; 50 separates "drawn" from "absent" (an empty visualizer window has none).
classes() {
  stream -map rgb -storage-type char "$1" - 2>/dev/null | python3 -c '
import sys
b = sys.stdin.buffer.read()
white = red = bone = 0
for i in range(0, len(b) - 2, 3):
    r, g, bl = b[i], b[i + 1], b[i + 2]
    if r > 240 and g > 240 and bl > 240: white += 1
    elif r > 110 and g < 70 and bl < 70: red += 1
    elif 80 < r < 160 and 70 < g < 150 and 60 < bl < 140 and r >= bl: bone += 1
print(white, red, bone)'
}
if [ -f "$tmp/shot2.png" ]; then
  read -r w0 b0 g0 < <(classes "$tmp/blank.png" 2>/dev/null || echo "0 0 0")
  best=""
  for s in shot1 shot2; do
    read -r w b g < <(classes "$tmp/$s.png")
    if [ "$w" -gt 100000 ] && [ "$b" -gt 50 ] && [ "$g" -gt 50 ]; then best="$s: white $w, muscle red $b, bone $g"; fi
  done
  [ -n "$best" ] || fail "no screenshot shows the leg (blank root: white $w0 red $b0 bone $g0; last: white $w red $b bone $g)"
else
  fail "no screenshot taken"
fi

[ $fails = 0 ] && echo "view.sh: all checks passed ($best)"
exit $((fails > 0))
