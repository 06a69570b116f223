#!/usr/bin/env bash
# The README's C example is the test program tests/unit/readme_example_test.c (STYLE T8), and the
# README's two set-up commands are the scripts CI uses.
set -euo pipefail
example=$(sed -n '/README-EXAMPLE-BEGIN/,/README-EXAMPLE-END/p' tests/unit/readme_example_test.c | sed '1d;$d')
readme=$(sed -n '/^```c$/,/^```$/p' README.md | sed '1d;$d')
if [ "$example" != "$readme" ]; then
  echo "README.md C example differs from tests/unit/readme_example_test.c" >&2
  diff <(echo "$example") <(echo "$readme") >&2 || true
  exit 1
fi
grep -q '^bash scripts/kick_lab.sh$' README.md || { echo "README lacks 'bash scripts/kick_lab.sh'" >&2; exit 1; }
grep -q '^bash scripts/test.sh$' README.md || { echo "README lacks 'bash scripts/test.sh'" >&2; exit 1; }
grep -q 'bash scripts/test.sh' .ci/run || { echo ".ci/run does not call the README's test command" >&2; exit 1; }
# the README's sample of the inverse run's header is what the run writes
cli="${1:-build/bin/dynsim}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
"$cli" run data/params_inverse.txt --out-dir "$tmp" --quiet
got=$(sed -n '1,/^endheader$/p' "$tmp/inverse.mot")
shown=$(sed -n '/^name sd_motion$/,/^endheader$/p' README.md)
if [ "$got" != "$shown" ]; then
  echo "README.md's inverse.mot header differs from what dynsim writes" >&2
  diff <(echo "$shown") <(echo "$got") >&2 || true
  exit 1
fi
cols=$(sed -n '13p' "$tmp/inverse.mot" | cut -f1-10 | tr '\t' ' ')
grep -q "^$(echo "$cols" | sed 's/ *$//' | tr ' ' '\t')" README.md || { echo "README lacks the column line '$cols'" >&2; exit 1; }
echo "1 passed, 0 failed"
