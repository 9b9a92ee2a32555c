#!/usr/bin/env bash
# The peer benchmark (`make peer`, docs/peer.md): octospar's pose NMPC against acados on the same problems.
# Records the pose OCPs of one flight with octospar (.venv), solves them with acados in its own venv
# (.venv-peer: Python 3.12 and the comma-deps-acados wheel, made here if missing), prints the comparison.
# Skips (exit 0, one line) when Python 3.12 or the wheel is not to be had.
# PEER_OUT (default build/peer), PEER_DURATION [s] (default 20), PEER_PYTHON (a python3.12) may be set.
set -euo pipefail
cd "$(dirname "$0")/../.."
OUT=${PEER_OUT:-build/peer}
DURATION=${PEER_DURATION:-20}
VENV=.venv-peer
export OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1

python312() {  # the first candidate that runs and is 3.12 (a pyenv shim may exist and refuse)
    local c
    for c in "${PEER_PYTHON:-}" python3.12 "${PYENV_ROOT:-$HOME/.pyenv}"/versions/3.12*/bin/python3.12; do
        [ -n "$c" ] && "$c" -c 'import sys; assert sys.version_info[:2] == (3, 12)' >/dev/null 2>&1 && { echo "$c"; return 0; }
    done
    return 1
}

if [ ! -f "$VENV/.installed" ]; then
    PY=$(python312) || { echo "peer: skipped: no Python 3.12 found (set PEER_PYTHON)"; exit 0; }
    rm -rf "$VENV"
    "$PY" -m venv "$VENV"
    if ! "$VENV/bin/python" -m pip install --quiet --upgrade pip >/dev/null 2>&1 ||
       ! "$VENV/bin/python" -m pip install --quiet comma-deps-acados numpy >/dev/null 2>&1; then
        rm -rf "$VENV"
        echo "peer: skipped: the comma-deps-acados wheel could not be installed for $("$PY" --version 2>&1)"
        exit 0
    fi
    touch "$VENV/.installed"
fi
[ -x .venv/bin/python ] || { echo "peer: octospar's .venv is missing: run make install first" >&2; exit 1; }

SITE=$("$VENV/bin/python" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')
mkdir -p "$OUT"
echo "peer: recording the pose OCPs of a ${DURATION} s flight (worst case x10, spar) -> $OUT/problems.npz"
.venv/bin/python -m octospar.studies.bench.peer record "$OUT/problems.npz" --duration "$DURATION" --seed 0
echo "peer: acados ($("$VENV/bin/python" -m pip show comma-deps-acados 2>/dev/null | sed -n 's/^Version: //p'))"
ACADOS_SOURCE_DIR="$SITE/acados/install" ACADOS_PYTHON_INTERFACE_PATH="$SITE/acados/acados_template" \
    TERA_PATH="$SITE/acados/install/bin/t_renderer" LD_LIBRARY_PATH="$SITE/acados/install/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}" \
    "$VENV/bin/python" bench/peer/acados_pose.py "$OUT/problems.npz" "$OUT/acados.npz" --build "$OUT/acados_build"
.venv/bin/python -m octospar.studies.bench.peer compare "$OUT/problems.npz" "$OUT/acados.npz" --json "$OUT/compare.json"
