"""The wheel carries everything a grade needs, and grades away from the checkout."""
from __future__ import annotations

import shutil
import subprocess
import tarfile
import zipfile

import pytest

from grader.io.labs import list_labs

from .conftest import COMPILE_ERROR, EXAMPLE, ROOT, clean_env, write_faulty

pytestmark = pytest.mark.slow


def _data_files(folder: str) -> set[str]:
    return {p.relative_to(ROOT).as_posix() for p in (ROOT / folder).rglob("*")
            if p.is_file() and "__pycache__" not in p.parts}


def test_the_wheel_lists_labs_scenes_and_references(built):
    names = set(zipfile.ZipFile(built.wheel).namelist())
    for folder in ("labs", "scenes", "reference_shaders"):
        expected = {f"grader/_data/{name}" for name in _data_files(folder)}
        assert expected and expected <= names, sorted(expected - names)[:5]
    for needed in ("grader/_data/reference_shaders/mutants/catalogue.toml", "grader/_data/scenes/lib/materials.toml",
                   "grader/_data/scenes/meshes/blob.obj", "grader/_data/labs/lighting-terms/starter/phong.frag"):
        assert needed in names
    if shutil.which("unzip") is None:
        return  # the zipfile listing above is the same check
    # unzip -l, as a teacher would check it
    listing = subprocess.run(["unzip", "-l", str(built.wheel)], capture_output=True, text=True, check=True).stdout
    assert "grader/_data/labs/normals/lab.toml" in listing and "grader/_data/scenes/sphere-point.toml" in listing


def test_the_sdist_carries_the_top_level_folders(built):
    names = {n.split("/", 1)[1] for n in tarfile.open(built.sdist).getnames() if "/" in n}
    for folder in ("labs", "scenes", "reference_shaders"):
        assert _data_files(folder) <= names
    assert "setup.py" in names and "MANIFEST.in" in names


def test_installed_glgrade_imports_from_its_venv(installed):
    proc = subprocess.run([str(installed.venv / "bin" / "python"), "-c", "import grader, sys; print(grader.__file__)"],
                          cwd=installed.workdir, env=clean_env(), capture_output=True, text=True, check=True)
    assert proc.stdout.startswith(str(installed.venv)), proc.stdout


def test_installed_glgrade_lists_every_lab(installed):
    proc = installed.run("labs", check=True)
    for lab in list_labs():
        assert lab.id in proc.stdout
    assert "…" not in proc.stdout


def test_installed_glgrade_grades_correct_faulty_and_broken(installed, tmp_path):
    good = installed.run("check", "lighting-terms", EXAMPLE)
    assert good.returncode == 0, good.stdout + good.stderr
    assert "PASS" in good.stdout
    bad = installed.run("check", "lighting-terms", write_faulty(tmp_path / "faulty"))
    assert bad.returncode == 1, bad.stdout + bad.stderr
    assert "emission-missing" in bad.stdout
    broken = installed.run("check", "lighting-terms", COMPILE_ERROR)
    assert broken.returncode == 1 and "phong.frag" in broken.stdout


def test_installed_glgrade_writes_and_grades_a_course(installed, tmp_path):
    """init reads its starter from the wheel's data; the course's lab grades next to the built-in ones."""
    course = tmp_path / "course"
    installed.run("init", course, check=True)
    listed = installed.run("--course", course, "labs", check=True).stdout
    assert "first-lab" in listed and "lighting-terms" in listed
    graded = installed.run("--course", course, "check", "first-lab", EXAMPLE)
    assert graded.returncode == 0 and "5/5 points" in graded.stdout, graded.stdout + graded.stderr


def test_installed_glgrade_grades_through_built_in_profiles(installed):
    # The profiles ship with the labs (labs/interfaces/); gl-compat's compatibility context
    # comes up from the installed package too.
    lab = ROOT / "tests" / "interfaces" / "labs" / "point-light-terms"
    for profile in ("learnopengl", "gl-compat"):
        shaders = ROOT / "tests" / "interfaces" / "shaders" / profile / "correct"
        proc = installed.run("check", lab, shaders, "--interface", profile)
        assert proc.returncode == 0 and "5/5 points" in proc.stdout, proc.stdout + proc.stderr
