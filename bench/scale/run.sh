#!/bin/sh
# bench/scale/run.sh: issue 13's scale benchmark in one run.
#   1. a virtual environment under ${XDG_CACHE_HOME:-~/.cache}/morsim-bench-venv
#      (Python 3.11 through pyenv when there is one: PyBullet has wheels up to
#      3.11) with mujoco, pybullet and numpy from PyPI; their versions printed;
#   2. bench/scale/peers.py: MuJoCo and PyBullet stepping the same boxes;
#   3. the C program (bench/scale/scale.c, built as <build>/bench/scale);
#   4. one table joining them, with ratios (bench/scale/table.py).
# Usage: bench/scale/run.sh [BUILD_DIR] [-- extra arguments for scale]
# Environment: ROBOTS (default 100,1000,10000), WINDOW (seconds per row, default 5),
# KINEMATIC_ROBOTS (default 100000), STARTUP (default 10000).
set -eu
here=$(cd "$(dirname "$0")" && pwd)
build=${1:-$here/../../build}
[ $# -gt 0 ] && shift
[ "${1:-}" = "--" ] && shift
robots=${ROBOTS:-100,1000,10000}
venv=${XDG_CACHE_HOME:-$HOME/.cache}/morsim-bench-venv
if [ ! -x "$venv/bin/python" ]; then
  if command -v pyenv >/dev/null 2>&1; then
    PYENV_VERSION=${PYENV_VERSION:-3.11.7} pyenv exec python -m venv "$venv"
  else
    python3.11 -m venv "$venv"
  fi
fi
"$venv/bin/python" -m pip install -q --disable-pip-version-check mujoco pybullet numpy
"$venv/bin/python" - <<'PY'
import sys, mujoco, numpy
from importlib.metadata import version
print(f"peers: Python {sys.version.split()[0]}, mujoco {mujoco.__version__}, "
      f"pybullet {version('pybullet')}, numpy {numpy.__version__} (PyPI)")
PY
out=$(mktemp -d "${TMPDIR:-/tmp}/morsim-scale.XXXXXX")
echo "load average before the peers: $(cut -d' ' -f1-3 /proc/loadavg)"
OMP_NUM_THREADS=1 "$venv/bin/python" "$here/peers.py" --robots "$robots" --json "$out/peers.json" | grep -v '^pybullet build time'
echo
"$build/bench/scale" --robots "$robots" --seconds "${WINDOW:-5}" \
  --kinematic-robots "${KINEMATIC_ROBOTS:-100000}" --startup "${STARTUP:-10000}" \
  --json "$out/morsim.json" "$@"
echo
python3 "$here/table.py" "$out/morsim.json" "$out/peers.json"
rm -rf "$out"
