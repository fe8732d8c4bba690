"""Errors the command line reports as a message and an exit code, never a traceback."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from grader.io.shaders import reference_sources

FAULTY = Path(__file__).resolve().parents[1] / "submissions" / "faulty"


def glgrade(*args) -> subprocess.CompletedProcess:
    script = Path(sys.executable).with_name("glgrade")
    return subprocess.run([str(script), *map(str, args)], capture_output=True, text=True, timeout=240,
                          env={**os.environ, "COLUMNS": "160"})


def _render(folder: Path, tmp_path: Path) -> subprocess.CompletedProcess:
    return glgrade("render", "sphere-directional", "--shaders", folder, "-o", tmp_path / "out.png")


@pytest.mark.slow
def test_render_with_a_compile_error_prints_the_students_error(tmp_path):
    proc = _render(FAULTY / "compile-error", tmp_path)
    assert proc.returncode == 1 and "Traceback" not in proc.stderr
    assert "phong.frag:8 (fragment): syntax error" in proc.stderr and not (tmp_path / "out.png").exists()


@pytest.mark.slow
def test_render_with_a_uniform_of_another_type_prints_the_interface_error(tmp_path):
    vert, frag = reference_sources("phong")
    (tmp_path / "phong.vert").write_text(vert.text.replace("uniform mat4 Pmatrix;", "uniform mat3 Pmatrix;")
                                         .replace("Pmatrix *", "mat4(Pmatrix) *"))
    (tmp_path / "phong.frag").write_text(frag.text)
    proc = _render(tmp_path, tmp_path)
    assert proc.returncode == 1 and "Traceback" not in proc.stderr
    assert "uniform Pmatrix is declared as mat3, but the lab's interface gives it as mat4" in proc.stderr


@pytest.mark.slow
def test_render_with_a_missing_file_says_which(tmp_path):
    (tmp_path / "phong.vert").write_text(reference_sources("phong")[0].text)
    proc = _render(tmp_path, tmp_path)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr and "phong.frag" in proc.stderr


@pytest.mark.slow
@pytest.mark.parametrize("command, folder_option", [("gradescope", "--submission"), ("prairielearn", "--student")])
@pytest.mark.parametrize("problem", ["lab", "folder"])
def test_platforms_with_a_missing_lab_or_folder_write_the_file_and_exit_0(tmp_path, command, folder_option, problem):
    """Exit 0: the platform reads the written "grader failed" result (PrairieLearn only after exit 0)."""
    lab = "no-such-lab" if problem == "lab" else "lighting-terms"
    folder = tmp_path / ("nowhere" if problem == "folder" else "empty")
    if problem == "lab":
        folder.mkdir()
    results = tmp_path / "results.json"
    proc = glgrade(command, lab, folder_option, folder, "--results", results, "--no-hidden")
    assert proc.returncode == 0 and "Traceback" not in proc.stderr, proc.stderr
    assert "the grader failed" in proc.stdout
    assert ("no-such-lab" if problem == "lab" else "nowhere") in proc.stderr
    d = json.loads(results.read_text())
    if command == "gradescope":
        assert d["extra_data"]["grader_failed"] is True
    else:
        assert d["gradable"] is False and d["format_errors"][0].startswith("grader failed")
