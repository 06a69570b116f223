#!/usr/bin/env bash
# The kick lab's steps with an already-built dynsim: scripts/lab_steps.sh DYNSIM OUTDIR.
set -euo pipefail
dynsim="$(realpath "$1")"; out="$2"
cd "$(dirname "$0")/.."
mkdir -p "$out"
echo "== 1. the model"
"$dynsim" check models/kick/kick.jnt models/kick/kick.msl
echo "lab: done; results in $out/"
