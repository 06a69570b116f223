#!/usr/bin/env bash
# ctest python/frontend: pytest over tests/python with Debian's own Python (/usr/bin/python3,
# never a PATH python3 from pyenv or elsewhere). Args: the c_reference program, the directory
# of libdynsim. Returns 77 (skipped) when numpy or pytest are missing (scripts/deps.sh installs
# python3-numpy, python3-pytest, python3-pandas, python3-matplotlib, python3-venv).
set -euo pipefail
py=/usr/bin/python3
[ -x "$py" ] || { echo "skip: no /usr/bin/python3"; exit 77; }
"$py" -c "import numpy, pytest" 2>/dev/null || {
  echo "skip: python3-numpy or python3-pytest missing (bash scripts/deps.sh installs them)"; exit 77; }
export DYN_C_REFERENCE="$1" DYNSIM_LIB="$2" PYTHONPATH="$PWD/python" PYTHONDONTWRITEBYTECODE=1
exec "$py" -m pytest -q -p no:cacheprovider tests/python
