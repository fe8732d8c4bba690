# The external-grader image for PrairieLearn questions graded by glgrade.
# Build it next to a glgrade wheel (glgrade-<version>-py3-none-any.whl, from
# `pip wheel --no-deps .` in a checkout, or the one in a gradescope-package zip):
#
#   cp /path/to/glgrade-*.whl examples/prairielearn/grader-image/
#   docker build -t registry.example.edu/cg-course/glgrade-grader:0.1.0 examples/prairielearn/grader-image
#
# and push it where PrairieLearn can pull it (the "image" of the question's info.json).
FROM ubuntu:24.04

# Python >= 3.11 and Mesa's software OpenGL (llvmpipe) through EGL: no GPU, no display.
RUN apt-get update \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
        python3 python3-venv libegl1 libegl-mesa0 libgl1-mesa-dri libgbm1 \
 && rm -rf /var/lib/apt/lists/*

# glgrade with its labs, scenes, reference shaders and mistake catalogue (all in the wheel).
COPY glgrade-*.whl /tmp/
RUN python3 -m venv /opt/glgrade \
 && /opt/glgrade/bin/pip install --no-cache-dir /tmp/glgrade-*.whl \
 && rm /tmp/glgrade-*.whl \
 && /opt/glgrade/bin/glgrade labs >/dev/null

# The entrypoint named in info.json's externalGradingOptions.
COPY glgrade-prairielearn /usr/local/bin/glgrade-prairielearn
RUN chmod 755 /usr/local/bin/glgrade-prairielearn
