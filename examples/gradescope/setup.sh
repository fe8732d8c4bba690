#!/usr/bin/env bash
# Gradescope runs this once, as root, when it builds the autograder image: use an
# Ubuntu 24.04 base image (glgrade needs Python >= 3.11).  The zip's files are in
# $ROOT/source.  Written by `glgrade gradescope-package`; AUTOGRADER_ROOT stands in
# for /autograder when the package is tried outside Gradescope.
set -euo pipefail
ROOT="${AUTOGRADER_ROOT:-/autograder}"
SOURCE="$ROOT/source"

# Python's venv and Mesa's software OpenGL (llvmpipe) through EGL; no GPU and no display needed.
if ! python3 -c "import ensurepip, venv" 2>/dev/null \
        || ! ldconfig -p 2>/dev/null | grep -q libEGL_mesa.so.0 || ! ls /usr/lib/*/dri/swrast_dri.so >/dev/null 2>&1; then
    apt-get update
    DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
        python3 python3-venv libegl1 libegl-mesa0 libgl1-mesa-dri libgbm1
fi

# The install step: glgrade, its labs, scenes and reference shaders are in the wheel.
python3 -m venv "$ROOT/glgrade-venv"
"$ROOT/glgrade-venv/bin/python" -m pip install --disable-pip-version-check "$SOURCE"/glgrade-*.whl

# Fail the build, not the first student, if headless OpenGL or the lab does not work here.
"$ROOT/glgrade-venv/bin/glgrade" info
"$ROOT/glgrade-venv/bin/glgrade" labs >/dev/null
