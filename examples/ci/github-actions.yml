# glgrade in a student's repository on GitHub.
# Copy to .github/workflows/glgrade.yml; set LAB and the git URL of the course's glgrade.
#
# On every push and pull request it grades the shaders at the repository root:
# compile errors appear as annotations on the shader lines, the score table in
# the job summary, and the checks in the JUnit test report.
name: glgrade

on:
  push:
  pull_request:

permissions:
  contents: read
  checks: write          # the JUnit report is published as a check run

jobs:
  grade:
    runs-on: ubuntu-24.04
    timeout-minutes: 15
    env:
      LAB: lighting-terms   # the lab id (glgrade labs lists them)
    steps:
      - uses: actions/checkout@v4

      - name: Install Mesa (software OpenGL through EGL, no display needed)
        run: |
          sudo apt-get update
          sudo apt-get install -y --no-install-recommends libegl1 libegl-mesa0 libgl1-mesa-dri libgbm1

      - uses: actions/setup-python@v5
        with:
          python-version: "3.12"

      - name: Install glgrade (the course's copy)
        # pip builds the wheel from the course's repository (labs, scenes, references included);
        # a wheel the course publishes works the same: pip install https://.../glgrade-0.1.0-py3-none-any.whl
        run: pip install "glgrade @ git+https://git.example.edu/cg-course/glgrade.git@2025-autumn"

      - name: Grade
        # prints annotations and appends the summary to $GITHUB_STEP_SUMMARY by itself
        run: glgrade check "$LAB" . --junit report.xml --html glgrade-report.html

      - name: Publish the test report
        if: ${{ !cancelled() }}
        uses: mikepenz/action-junit-report@v5
        with:
          report_paths: report.xml
          check_name: glgrade ${{ env.LAB }}
          detailed_summary: true

      - name: Keep the HTML report (pictures of every check)
        if: ${{ !cancelled() }}
        uses: actions/upload-artifact@v4
        with:
          name: glgrade-report
          path: glgrade-report.html
          if-no-files-found: ignore
