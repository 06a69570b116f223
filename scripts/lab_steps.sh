#!/usr/bin/env bash
# The kicking lab, step by step, with an already-built dynsim:
#   bash scripts/lab_steps.sh DYNSIM OUTDIR
# (README command 1, scripts/kick_lab.sh, builds dynsim and calls this.) Every result lands in
# OUTDIR; the inputs in models/ and data/ are only read.
set -euo pipefail
dynsim="$(realpath "$1")"; out="$2"
cd "$(dirname "$0")/.."
mkdir -p "$out"
out="$(realpath "$out")"
step() { echo; echo "== $*"; }

step "1. the model: models/kick/kick.jnt + kick.msl"
"$dynsim" check models/kick/kick.jnt models/kick/kick.msl data/kick.mot data/inverse.ktx \
  data/params_inverse.txt data/params_forward.txt
"$dynsim" describe models/kick/kick.jnt models/kick/kick.msl > "$out/model.txt"
"$dynsim" geometry models/kick/kick.jnt models/kick/kick.msl --at hip_flexion=0,knee_flexion=60 \
  > "$out/geometry_hip0_knee60.txt"
echo "model summary in $out/model.txt, moment arms at hip 0 / knee 60 deg in $out/geometry_hip0_knee60.txt"

step "2. inverse dynamics of the measured kick (inverse.ktx, GCV spline at 10 Hz)"
"$dynsim" run data/params_inverse.txt --out-dir "$out"

step "2b. the lab's good check: the inverse-dynamics torques drive a forward run (no muscles)"
mkdir -p "$out/torque_check"
"$dynsim" run data/params_forward.txt --muscles none --apply-torques "$out/inverse.mot" \
  --out-dir "$out/torque_check"
echo "forward run vs smoothed kinematics (deg):"
python3 scripts/mot_diff.py "$out/inverse.mot" "$out/torque_check/forward.mot" hip_flexion,knee_flexion

step "3. sensitivity of the joint moments to the kinematics"
"$dynsim" sensitivity data/params_inverse.txt --csv "$out/sensitivity.csv" | tee "$out/sensitivity.txt"

step "4. forward dynamics with the first-guess excitations (data/kick_guess.msl)"
"$dynsim" run data/params_forward.txt --out-dir "$out"

step "5a. first guess from the motion itself: static optimization along the nominal kick"
# Notes (issue 11): the inverse-dynamics torques of the target, per row the activations of the
# three muscles that minimize sum a^2 while sum r F = torque (NLopt SLSQP; tendon in static
# equilibrium with the fibre), the activation dynamics inverted to excitations, and one pulse
# per muscle fitted; rows the three muscles cannot make are reported as torque residuals.
# static.mot has <m>_act, <m>_exc, <m>_pulse_exc and <q>_torque / _musc_torque / _resid_torque.
"$dynsim" optimize data/params_forward.txt --target data/kick.mot --static-only \
  -o "$out/optimized.msl"
"$dynsim" plot "$out/static.mot" \
  --columns rect_fem_act,glut_max2_act,med_gas_act,rect_fem_pulse_exc,glut_max2_pulse_exc,med_gas_pulse_exc,hip_flexion_resid_torque,knee_flexion_resid_torque \
  --title "Static optimization: activations, fitted pulses, torque residuals" \
  -o "$out/static_guess.png"

step "5b. find the excitations of rect_fem, glut_max2, med_gas that reproduce the nominal kick"
# Notes: from that guess, a Levenberg-Marquardt polish of the trajectory fit; if it does not
# reach 0.01 deg, CMA-ES (pagmo) around the guess with IPOP restarts, each followed by another
# polish. On 50 random held-out kicks this reaches RMS <= 0.5 deg (benchmarks/README.md gives
# the measured rate and times); "why is it hard to guess the patterns?": --restarts K reports
# the spread of each parameter among equally good solutions.
"$dynsim" optimize data/params_forward.txt --target data/kick.mot \
  --muscles rect_fem,glut_max2,med_gas -o "$out/optimized.msl"

step "6. plots and animation"
bash scripts/lab_plots.sh "$dynsim" "$out"
"$dynsim" plot "$out/optimized.mot" data/kick.mot --columns hip_flexion,knee_flexion \
  --title "Optimized excitations (solid) vs nominal kick (dashed)" -o "$out/optimized_vs_nominal.png"
"$dynsim" animate models/kick/kick.jnt "$out/optimized.msl" "$out/optimized.mot" \
  --ghost data/kick.mot --fps 50 -o "$out/optimized_kick.gif"
echo "optimized kick: $out/optimized_vs_nominal.png, $out/optimized_kick.gif (nominal as ghost)"

echo
echo "lab: done; results in $out/"
ls -1 "$out"
