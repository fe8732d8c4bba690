"""The PrairieLearn example: the grader image's entrypoint run on a stand-in /grade layout.

As in docs/platforms.md: PrairieLearn puts the student's files in /grade/student and the
question's tests/ folder in /grade/tests, runs info.json's entrypoint in the image built
from examples/prairielearn/grader-image/Dockerfile, then reads /grade/results/results.json.
Docker is not run here; the entrypoint script is, with GRADE_ROOT standing in for /grade
and GLGRADE for the image's /opt/glgrade/bin/glgrade (the session's installed wheel).
"""
from __future__ import annotations

import json
import re
import shutil
import subprocess
from pathlib import Path

import pytest

from grader.io.labs import find_lab

from .conftest import COMPILE_ERROR, EXAMPLE, ROOT, clean_env, write_faulty
from .schemas import validate_prairielearn

pytestmark = pytest.mark.slow
EXAMPLES = ROOT / "examples" / "prairielearn"
IMAGE = EXAMPLES / "grader-image"
QUESTION = EXAMPLES / "questions" / "glgrade-lighting-terms"


def _grade(installed, tmp_path: Path, student: Path, tests: Path = QUESTION / "tests") -> dict:
    grade = tmp_path / "grade"
    shutil.copytree(student, grade / "student")
    shutil.copytree(tests, grade / "tests")
    env = clean_env(GRADE_ROOT=str(grade), GLGRADE=str(installed.glgrade))
    proc = subprocess.run([str(IMAGE / "glgrade-prairielearn")], cwd=installed.workdir, env=env,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    d = json.loads((grade / "results" / "results.json").read_text())
    validate_prairielearn(d)
    return d


def test_correct_submission_scores_one(installed, tmp_path):
    d = _grade(installed, tmp_path, EXAMPLE)
    assert d["gradable"] is True and d["score"] == 1.0


def test_faulty_submission_scores_part_and_says_why(installed, tmp_path):
    d = _grade(installed, tmp_path, write_faulty(tmp_path / "faulty"))
    assert d["gradable"] is True and 0 < d["score"] < 1
    assert any("emission-missing" in t.get("output", "") + t.get("message", "") for t in d["tests"])


def test_non_compiling_submission_is_not_gradable_with_the_error(installed, tmp_path):
    d = _grade(installed, tmp_path, COMPILE_ERROR)
    assert d["gradable"] is False and any("phong.frag" in e for e in d["format_errors"])


def test_a_question_without_a_lab_still_gets_a_result(installed, tmp_path):
    empty = tmp_path / "no-tests"
    empty.mkdir()
    d = _grade(installed, tmp_path, EXAMPLE, tests=empty)
    assert d["gradable"] is False and "grader failed" in d["format_errors"][0]


def test_the_example_question_and_image_agree():
    info = json.loads((QUESTION / "info.json").read_text())
    options = info["externalGradingOptions"]
    assert info["gradingMethod"] == "External" and options["enabled"] is True
    assert options["timeout"] > 100  # more than the entrypoint's --timeout for glgrade
    dockerfile = (IMAGE / "Dockerfile").read_text()
    assert f"COPY glgrade-prairielearn {options['entrypoint']}" in dockerfile
    assert re.search(r"pip install .*glgrade-\*\.whl", dockerfile) and "libgl1-mesa-dri" in dockerfile
    lab = find_lab((QUESTION / "tests" / "lab").read_text().strip())
    html = (QUESTION / "question.html").read_text()
    for name in lab.files:  # an editor per file, with the lab's own starter
        assert f'file-name="{name}"' in html
        assert (QUESTION / "starter" / name).read_text() == (lab.root / "starter" / name).read_text()


def test_a_questions_interface_profile_is_passed_to_glgrade(installed, tmp_path):
    """tests/interface.toml beside tests/lab: the class's own uniform name gets full marks through it."""
    from grader.io.locations import labs_dir

    text = (labs_dir() / "interfaces" / "glgrade.toml").read_text()
    assert text.count('light_count = "numLights"') == 1
    tests = tmp_path / "tests"
    shutil.copytree(QUESTION / "tests", tests)
    # a profile of the class's own (a built-in's name on a changed copy is refused: docs/interface.md)
    own = text.replace('light_count = "numLights"', 'light_count = "lightCount"').replace(
        'name = "glgrade"', 'name = "our-class"')
    (tests / "interface.toml").write_text(own)
    student = tmp_path / "renamed"
    shutil.copytree(EXAMPLE, student)
    frag = student / "phong.frag"
    frag.write_text(frag.read_text().replace("numLights", "lightCount"))
    assert _grade(installed, tmp_path / "with", student, tests)["score"] == 1.0
    assert _grade(installed, tmp_path / "without", student)["score"] < 1.0
