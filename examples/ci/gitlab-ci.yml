# glgrade in a student's repository on GitLab.
# Copy to .gitlab-ci.yml (or include it); set LAB and the git URL of the course's glgrade.
#
# The JUnit report shows in the pipeline's "Tests" tab and in merge requests;
# the HTML report (with the pictures) is kept as a browsable artifact.
glgrade:
  image: python:3.12-slim-bookworm
  variables:
    LAB: lighting-terms        # the lab id (glgrade labs lists them)
    PIP_DISABLE_PIP_VERSION_CHECK: "1"
  before_script:
    # Mesa: software OpenGL (llvmpipe) through EGL, no display needed; git for pip's git+ URL
    - apt-get update
    - apt-get install -y --no-install-recommends git libegl1 libegl-mesa0 libgl1-mesa-dri libgbm1
    # pip builds the wheel from the course's repository (labs, scenes, references included)
    - pip install "glgrade @ git+https://gitlab.example.edu/cg-course/glgrade.git@2025-autumn"
  script:
    - glgrade check "$LAB" . --junit report.xml --html glgrade-report.html
  artifacts:
    when: always
    expire_in: 4 weeks
    expose_as: glgrade report
    paths:
      - glgrade-report.html
    reports:
      junit: report.xml
