#!/usr/bin/env bash
# One-time (and idempotent) set-up: Mesa's EGL + llvmpipe if missing, a venv
# in .venv with glgrade installed editable, every extra (teacher, cluster) and the test tools.
set -euo pipefail
cd "$(dirname "$0")/.."

need_mesa=0
for lib in libEGL.so.1 libEGL_mesa.so.0; do
    ldconfig -p 2>/dev/null | grep -q "$lib" || need_mesa=1
done
ls /usr/lib/*/dri/swrast_dri.so >/dev/null 2>&1 || need_mesa=1
SUDO=""; [ "$(id -u)" = 0 ] || SUDO="sudo"
apt_updated=0
apt_install() {  # quiet unless it fails
    if [ "$apt_updated" = 0 ]; then $SUDO apt-get update -qq; apt_updated=1; fi
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "$@" >/dev/null
}
if [ "$need_mesa" = 1 ]; then
    echo "setup: installing Mesa EGL/llvmpipe (libegl1 libegl-mesa0 libgl1-mesa-dri libgbm1)"
    apt_install libegl1 libegl-mesa0 libgl1-mesa-dri libgbm1
fi
# The HTML report tests look at the pages in a real browser (tests/report/test_report_browser.py);
# grading needs no browser, so a machine where it cannot be installed only skips those tests.
if ! command -v chromium >/dev/null 2>&1 && ! command -v chromium-browser >/dev/null 2>&1 \
        && ! command -v google-chrome >/dev/null 2>&1; then
    echo "setup: installing Chromium for the HTML report tests"
    if ! (apt_install chromium) 2>/dev/null; then
        echo "setup: could not install Chromium: the browser tests of the HTML reports will be skipped" >&2
    fi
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
    if ! { .venv/bin/python -m pip install -q --upgrade pip && .venv/bin/python -m pip install -q -e ".[test,teacher,cluster]"; } >"$log" 2>&1; then
        cat "$log" >&2
        echo "setup: pip install failed (log: $log)" >&2
        exit 1
    fi
    touch "$stamp"
fi
