"""glgrade gradescope-package's zip, unpacked into a stand-in for /autograder and run as Gradescope would.

The steps are those of docs/platforms.md: the zip's files go to $ROOT/source,
setup.sh runs once (its apt step is skipped because Mesa is here; its install step
makes $ROOT/glgrade-venv and pip-installs the zip's wheel), then run_autograder runs
for each submission placed in $ROOT/submission and leaves $ROOT/results/results.json.
Offline, pip gets ``PIP_NO_DEPS``/``PIP_NO_INDEX`` and the venv is made beforehand with
the developer's dependencies on its path (conftest.make_venv); setup.sh's own
``python3 -m venv`` then only adds pip to it, and its pip command installs the wheel.
"""
from __future__ import annotations

import json
import os
import shutil
import stat
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from .conftest import COMPILE_ERROR, EXAMPLE, ROOT, clean_env, make_venv, write_faulty
from .schemas import validate_gradescope
from grader.model.request import GradingRequest, WorkerLimits

pytestmark = pytest.mark.slow
LAB = "lighting-terms"


@pytest.fixture(scope="module")
def autograder(tmp_path_factory, built):
    """$ROOT after the image build: the zip unpacked to source/, setup.sh run."""
    work = tmp_path_factory.mktemp("gradescope")
    package = work / "autograder.zip"
    proc = subprocess.run([sys.executable, "-m", "grader.cli", "gradescope-package", LAB, "-o", package,
                           "--wheel", built.wheel], capture_output=True, text=True, env=clean_env(), cwd=work)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    root = work / "autograder"
    with zipfile.ZipFile(package) as zf:
        assert {"setup.sh", "run_autograder", built.wheel.name} <= set(zf.namelist())
        zf.extractall(root / "source")
        for info in zf.infolist():  # zipfile drops the mode bits; Gradescope keeps them
            mode = info.external_attr >> 16
            if mode:
                (root / "source" / info.filename).chmod(stat.S_IMODE(mode))
    assert os.access(root / "source" / "run_autograder", os.X_OK)
    make_venv(root / "glgrade-venv")
    shims = work / "bin"  # python3 is the interpreter the dependencies were installed for
    shims.mkdir()
    (shims / "python3").symlink_to(getattr(sys, "_base_executable", sys.executable))
    env = clean_env(AUTOGRADER_ROOT=str(root), PIP_NO_DEPS="1", PIP_NO_INDEX="1",
                    PATH=f"{shims}{os.pathsep}{os.environ['PATH']}")
    setup = subprocess.run(["bash", "setup.sh"], cwd=root / "source", env=env, capture_output=True, text=True,
                           timeout=300)
    assert setup.returncode == 0, setup.stdout + setup.stderr
    assert "llvmpipe" in setup.stdout  # glgrade info ran in the new venv
    # Gradescope copies run_autograder to $ROOT and runs it from there
    shutil.copy2(root / "source" / "run_autograder", root / "run_autograder")
    return root, env


def _run(autograder, files: Path) -> dict:
    root, env = autograder
    shutil.rmtree(root / "submission", ignore_errors=True)
    shutil.copytree(files, root / "submission")
    proc = subprocess.run([str(root / "run_autograder")], cwd=root, env=env, capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    d = json.loads((root / "results" / "results.json").read_text())
    validate_gradescope(d)
    return d


def test_the_glgrade_in_use_is_the_zips(autograder):
    root, env = autograder
    out = subprocess.run([str(root / "glgrade-venv" / "bin" / "python"), "-c", "import grader; print(grader.__file__)"],
                         env=env, cwd=root, capture_output=True, text=True, check=True).stdout
    assert out.startswith(str(root / "glgrade-venv")) and str(ROOT) not in out


def test_correct_submission_gets_every_point(autograder):
    d = _run(autograder, EXAMPLE)
    assert d["score"] == d["max_score"] == 15 and all(t["status"] == "passed" for t in d["tests"])
    assert d["extra_data"]["lab"] == LAB


def test_faulty_submission_is_told_why(autograder, tmp_path):
    d = _run(autograder, write_faulty(tmp_path / "faulty"))
    assert 0 < d["score"] < d["max_score"]
    failed = [t for t in d["tests"] if t["status"] == "failed"]
    assert failed and any("emission-missing" in t["output"] for t in failed)


def test_non_compiling_submission_shows_the_error(autograder):
    d = _run(autograder, COMPILE_ERROR)
    assert d["score"] == 0 and d["max_score"] == 15
    first = d["tests"][0]
    assert first["name"] == "Shaders compile" and first["status"] == "failed" and "phong.frag" in first["output"]


def test_a_grader_that_dies_still_leaves_a_visible_result(autograder, tmp_path):
    """run_autograder's own fallback, with the venv's glgrade broken."""
    root, env = autograder
    glgrade = root / "glgrade-venv" / "bin" / "glgrade"
    saved = glgrade.read_bytes()
    try:
        glgrade.write_text("#!/bin/sh\nexit 3\n")
        d = _run(autograder, EXAMPLE)
    finally:
        glgrade.write_bytes(saved)
    assert d["score"] == 0 and d["max_score"] == 15
    assert d["tests"][0]["visibility"] == "visible" and "status 3" in d["tests"][0]["output"]


def test_examples_folder_holds_what_the_command_writes(built):
    """examples/gradescope/ is the command's output for lighting-terms, so the docs show the real thing."""
    from grader.commands.deploy import autograder_scripts
    from grader.io.labs import find_lab

    scripts = autograder_scripts(GradingRequest.of(find_lab(LAB), limits=WorkerLimits(timeout=120)), with_course=False)
    for name, text in scripts.items():
        assert (ROOT / "examples" / "gradescope" / name).read_text() == text, name


def test_a_course_lab_ships_its_course(autograder, built, tmp_path):
    """With --course the zip carries the course and run_autograder passes --course to glgrade."""
    root, env = autograder
    course = tmp_path / "my-course"
    package = tmp_path / "course.zip"
    for args in (("init", course), ("--course", course, "gradescope-package", "first-lab", "-o", package,
                                    "--wheel", built.wheel)):
        proc = subprocess.run([sys.executable, "-m", "grader.cli", *map(str, args)], capture_output=True, text=True,
                              env=clean_env(), cwd=tmp_path)
        assert proc.returncode == 0, proc.stdout + proc.stderr
    other = tmp_path / "autograder"
    with zipfile.ZipFile(package) as zf:
        assert "course/labs/first-lab/lab.toml" in zf.namelist() and "course/scenes/course-sphere.toml" in zf.namelist()
        zf.extractall(other / "source")
    (other / "glgrade-venv").symlink_to(root / "glgrade-venv")  # the image setup.sh built above
    script = other / "run_autograder"
    shutil.copy2(other / "source" / "run_autograder", script)
    script.chmod(0o755)
    assert '--course "$ROOT/source/course"' in script.read_text()
    d = _run((other, {**env, "AUTOGRADER_ROOT": str(other)}), EXAMPLE)
    assert d["score"] == d["max_score"] == 5 and d["extra_data"]["lab"] == "first-lab"


def test_an_interface_file_is_shipped_and_passed_to_glgrade(autograder, built, tmp_path):
    """--interface FILE: the profile goes into the zip, run_autograder names it, and a class whose shaders call
    the light count ``lightCount`` gets full marks through it (the same files fail glgrade's own profile)."""
    from grader.io.locations import labs_dir

    root, env = autograder
    text = (labs_dir() / "interfaces" / "glgrade.toml").read_text()
    assert text.count('light_count = "numLights"') == 1 and text.count('name = "glgrade"') == 1
    profile = tmp_path / "our course.toml"
    profile.write_text(text.replace('light_count = "numLights"', 'light_count = "lightCount"')
                           .replace('name = "glgrade"', 'name = "our-course"'))
    submission = tmp_path / "renamed"
    shutil.copytree(EXAMPLE, submission)
    frag = submission / "phong.frag"
    assert frag.read_text().count("numLights") == 2
    frag.write_text(frag.read_text().replace("numLights", "lightCount"))
    package = tmp_path / "interface.zip"
    proc = subprocess.run([sys.executable, "-m", "grader.cli", "gradescope-package", LAB, "-o", package,
                           "--wheel", built.wheel, "--interface", profile], capture_output=True, text=True,
                          env=clean_env(), cwd=tmp_path)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    other = tmp_path / "autograder"
    with zipfile.ZipFile(package) as zf:
        assert zf.read("interface/our course.toml").decode() == profile.read_text()
        zf.extractall(other / "source")
    (other / "glgrade-venv").symlink_to(root / "glgrade-venv")
    script = other / "run_autograder"
    shutil.copy2(other / "source" / "run_autograder", script)
    script.chmod(0o755)
    assert '--interface "$ROOT/source/interface/"\'our course.toml\'' in script.read_text()
    profile.unlink()  # the container has only the zip's copy
    d = _run((other, {**env, "AUTOGRADER_ROOT": str(other)}), submission)
    assert d["score"] == d["max_score"] == 15, json.dumps(d)[:2000]
    assert _run(autograder, submission)["score"] < 15  # the lab's own profile: lightCount is never set

    bad = subprocess.run([sys.executable, "-m", "grader.cli", "gradescope-package", LAB, "-o", tmp_path / "bad.zip",
                          "--wheel", built.wheel, "--interface", "learnopengI"], capture_output=True, text=True,
                         env=clean_env(), cwd=tmp_path)
    assert bad.returncode == 2 and "learnopengl" in bad.stderr and not (tmp_path / "bad.zip").exists()
