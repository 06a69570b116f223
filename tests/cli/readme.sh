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
echo "1 passed, 0 failed"
