#!/usr/bin/env bash
# lab_plots.sh -- the figures of the kicking lab, from the run products in one folder.
# usage: scripts/lab_plots.sh DYNSIM OUTDIR [NOMINAL.mot]
#   DYNSIM   the dynsim binary (e.g. build/bin/dynsim)
#   OUTDIR   folder with inverse.mot (the inverse-dynamics run) and forward.mot (the forward
#            run); the figures are written there too
#   NOMINAL  the nominal kick (default data/kick.mot)
# env: JNT, MSL (default models/kick/kick.jnt, models/kick/kick.msl) give the model geometry
# for the animation. Paths may be relative to the caller's directory.
set -euo pipefail
[ $# -ge 2 ] || { echo "usage: scripts/lab_plots.sh DYNSIM OUTDIR [NOMINAL.mot]" >&2; exit 1; }
abs() { case "$1" in /*) printf '%s' "$1" ;; *) printf '%s/%s' "$PWD" "$1" ;; esac; }
dynsim="$(abs "$1")"
out="$(abs "$2")"
cd "$(dirname "$0")/.."
nominal="$(abs "${3:-data/kick.mot}")"
jnt="$(abs "${JNT:-models/kick/kick.jnt}")"
msl="$(abs "${MSL:-models/kick/kick.msl}")"
inv="$out/inverse.mot"
fwd="$out/forward.mot"
for f in "$inv" "$fwd" "$nominal"; do
  [ -f "$f" ] || { echo "lab_plots: $f is missing (run the inverse and forward steps first)" >&2; exit 2; }
done

q=--quiet
# 1. the lab's question: when do the peak moments occur relative to the kinematics? Moments on
#    top, angles below on the same time axis; dotted lines mark each moment's extremes.
"$dynsim" plot "$inv" --columns hip_flexion_torque,knee_flexion_torque,hip_flexion,knee_flexion \
  --mark-peaks -o "$out/inverse_torques.png" \
  --title "Inverse dynamics: net joint moments (top) and joint angles (bottom); dotted = moment extremes" >/dev/null
# 2. the forward kick against the nominal one (solid forward, dashed nominal)
"$dynsim" plot "$fwd" "$nominal" --preset angles -o "$out/forward_vs_nominal.png" \
  --title "Forward simulation (solid) vs nominal kick (dashed): joint angles" >/dev/null
# 3. muscle forces and activations
"$dynsim" plot "$fwd" --preset forces -o "$out/muscle_forces.png" \
  --title "Forward simulation: muscle forces" >/dev/null
"$dynsim" plot "$fwd" --preset activations -o "$out/muscle_activations.png" \
  --title "Forward simulation: muscle activations" >/dev/null 2>&1
# 4. hip reaction load and its parts: muscles, gravity, motion (inertial)
"$dynsim" plot "$fwd" --preset reactions --joint hip -o "$out/hip_reactions.png" \
  --title "Hip reaction load on the femur (pelvis frame): total = muscles + gravity + inertial" >/dev/null
# 5. the animation, the nominal kick as a grey ghost; 50 fps plays in real time (GIF delays
#    are whole hundredths of a second, at least 2)
"$dynsim" animate "$jnt" "$msl" "$fwd" --ghost "$nominal" --fps 50 -o "$out/kick.gif" $q

echo "lab plots in $out:"
for f in inverse_torques.png forward_vs_nominal.png muscle_forces.png muscle_activations.png \
         hip_reactions.png kick.gif; do
  echo "  $out/$f"
done
