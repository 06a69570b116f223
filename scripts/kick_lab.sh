#!/usr/bin/env bash
# README command 1: install dependencies, build, and run the kicking lab end to end on the
# bundled model and data; all results land in lab_out/ (or $1).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/deps.sh
bash scripts/build.sh build
out="${1:-lab_out}"
exec bash scripts/lab_steps.sh build/bin/dynsim "$out"
