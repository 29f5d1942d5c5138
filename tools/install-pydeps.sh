#!/usr/bin/env bash
# The Python packages Debian does not ship, from PyPI, into a virtual environment that also
# sees Debian's python3-* packages (numpy, matplotlib, pytest): $SOFTGRASP_VENV (default
# /opt/softgrasp-venv). numpy is pinned to Debian's version so that pip never replaces it.
#   mujoco            the MJCF export test (softgrasp export mjcf)
#   cantools          the DBC test (decoding a HIL CAN log)
#   cvxpy, clarabel   the force-solver benchmark's reference column (make bench)
# Idempotent: does nothing when every module imports. Never fails the caller: a package that
# cannot be installed here leaves the tests that need it SKIPPED (they say which and why).
set -uo pipefail
venv="${SOFTGRASP_VENV:-/opt/softgrasp-venv}"
mods=(mujoco cantools cvxpy clarabel)
reqs=(mujoco==4.2.0 cantools==45.1.0 cvxpy==1.7.5 clarabel==0.11.1 scipy==1.15.3)
imports=$(IFS=,; echo "${mods[*]}")
if [ -x "$venv/bin/python" ] && "$venv/bin/python" -c "import $imports" 2>/dev/null; then
  echo "deps: python packages present in $venv (${mods[*]})"
  exit 0
fi
if [ ! -x "$venv/bin/python" ]; then
  /usr/bin/python3 -m venv --system-site-packages "$venv" || { echo "deps: cannot create $venv: the tests needing ${mods[*]} will be skipped" >&2; exit 0; }
fi
np=$(/usr/bin/python3 -c 'import numpy; print(numpy.__version__)' 2>/dev/null || true)
constraints=$(mktemp)
[ -n "$np" ] && echo "numpy==$np" > "$constraints"
echo "deps: pip install ${reqs[*]} into $venv"
if ! "$venv/bin/pip" install -q -c "$constraints" "${reqs[@]}"; then
  echo "deps: pip could not install ${reqs[*]}: the tests needing them will be skipped" >&2
fi
rm -f "$constraints"
exit 0
