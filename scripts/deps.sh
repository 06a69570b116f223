#!/usr/bin/env bash
# Install the Debian packages dynsim needs (build, tests, plots, animation). Idempotent: skips
# apt when everything is already installed. See README "Dependencies" for why each is here.
set -euo pipefail
PKGS="cmake make gcc g++ clang pkg-config libsimbody-dev libsundials-dev libsuitesparse-dev libnlopt-dev libpagmo-dev
      libdragonbox-dev
      gnuplot-nox libcairo2-dev libgif-dev xvfb xauth imagemagick python3"
# the Python and Octave front ends (python/, octave/): package, MEX build, tests, examples
PKGS="$PKGS python3-venv python3-numpy python3-pytest python3-pandas python3-matplotlib
      octave liboctave-dev fonts-freefont-otf"
missing=""
for p in $PKGS; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
if [ -n "$missing" ]; then
  echo "deps: installing:$missing"
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -q
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends $missing
fi
