#!/usr/bin/env bash
# Gradescope runs this once, as root, when it builds the autograder image (Ubuntu).
# Zip it with run_autograder at the root of the archive (zip the files, not their folder).
set -euo pipefail

apt-get update
apt-get install -y --no-install-recommends \
    git python3-pip python3-venv \
    libegl1 libegl-mesa0 libgl1-mesa-dri libgbm1   # Mesa: software OpenGL through EGL

python3 -m venv /opt/glgrade
/opt/glgrade/bin/pip install --upgrade pip

# The course's copy of glgrade (labs, reference shaders, mistake catalogue).
# Either from its git repository (a deploy token in the URL if it is private) ...
/opt/glgrade/bin/pip install "glgrade @ git+https://git.example.edu/cg-course/glgrade.git@2025-autumn"
# ... or from a wheel shipped in the autograder zip, which needs no network at build time:
# /opt/glgrade/bin/pip install /autograder/source/glgrade-*.whl

# Fail the build, not the first student, if headless OpenGL does not work here.
/opt/glgrade/bin/glgrade info
