#!/usr/bin/env bash
# ctest octave/frontend: the MEX interface (octave/, built into <build>/octave) under Octave,
# against the C reference results. Args: the c_reference program, the directory of libdynsim.
# Returns 77 (skipped) when octave-cli or the built MEX file is missing (scripts/deps.sh
# installs octave and liboctave-dev; CMake builds the MEX when it finds mkoctfile).
set -euo pipefail
command -v octave-cli >/dev/null || { echo "skip: octave-cli missing (bash scripts/deps.sh installs it)"; exit 77; }
bdir="${DYN_BUILD_DIR:-build}"
[ -f "$bdir/octave/dynsim_mex.mex" ] || { echo "skip: $bdir/octave/dynsim_mex.mex not built (mkoctfile missing at configure time)"; exit 77; }
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
"$1" results "$tmp" > "$tmp/ref.json"
export DYN_REF_JSON="$tmp/ref.json" DYN_TMP="$tmp" DYN_OCTAVE_DIR="$bdir/octave"
oct=(octave-cli --no-gui --norc --no-history -q)
"${oct[@]}" tests/octave/test_dynsim.m
# the README's snippet uses addpath('build/octave') as written: run it against this build
"${oct[@]}" --eval "addpath('$bdir/octave'); source('tests/octave/test_readme.m')"
"${oct[@]}" tests/octave/test_kick_lab.m
