#!/usr/bin/env bash
# Rebuild the stored regression references tests/regression/reference/std_*.mot from the
# bundled lab runs (STYLE T5). A changed reference is reviewed as a diff, with the reason in the
# commit. Usage: bash scripts/make_regression_refs.sh [path/to/dynsim]
set -euo pipefail
cd "$(dirname "$0")/.."
dynsim="${1:-build/bin/dynsim}"
ref=tests/regression/reference
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
"$dynsim" run data/params_inverse.txt --out-dir "$tmp" --quiet
"$dynsim" run data/params_forward.txt --out-dir "$tmp" --quiet
cp "$tmp/inverse.mot" "$ref/std_inverse.mot"
cp "$tmp/forward.mot" "$ref/std_forward.mot"
echo "wrote $ref/std_inverse.mot $ref/std_forward.mot"
