#!/usr/bin/env bash
# One-time (and idempotent) set-up: Mesa's EGL + llvmpipe if missing, a venv
# in .venv with glgrade installed editable and the test tools.
set -euo pipefail
cd "$(dirname "$0")/.."

need_mesa=0
for lib in libEGL.so.1 libEGL_mesa.so.0; do
    ldconfig -p 2>/dev/null | grep -q "$lib" || need_mesa=1
done
ls /usr/lib/*/dri/swrast_dri.so >/dev/null 2>&1 || need_mesa=1
if [ "$need_mesa" = 1 ]; then
    echo "setup: installing Mesa EGL/llvmpipe (libegl1 libegl-mesa0 libgl1-mesa-dri libgbm1)"
    SUDO=""; [ "$(id -u)" = 0 ] || SUDO="sudo"
    $SUDO apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq libegl1 libegl-mesa0 libgl1-mesa-dri libgbm1 >/dev/null
fi

PYTHON="${PYTHON:-python3}"
if [ ! -x .venv/bin/python ]; then
    "$PYTHON" -m venv .venv
fi
stamp=.venv/.glgrade-installed
if [ ! -f "$stamp" ] || [ pyproject.toml -nt "$stamp" ]; then
    # pip's notes (index warnings, setuptools' editable-install banner) go to a log that
    # is shown only when the install fails, so a passing set-up and CI run stay quiet.
    log=.venv/setup-pip.log
    if ! { .venv/bin/python -m pip install -q --upgrade pip && .venv/bin/python -m pip install -q -e ".[test]"; } >"$log" 2>&1; then
        cat "$log" >&2
        echo "setup: pip install failed (log: $log)" >&2
        exit 1
    fi
    touch "$stamp"
fi
