"""`glgrade interface` on files it cannot read, and `gradescope-package --wheel` with what is not a
glgrade wheel, are errors, not a quiet success (issue 24, item 14)."""
from __future__ import annotations

import zipfile

import pytest
from click.testing import CliRunner

from grader.cli import main


def _run(*args):
    return CliRunner().invoke(main, [str(a) for a in args], catch_exceptions=False)


@pytest.mark.parametrize("files", [{}, {"phong.vert": b"\x00\x01\x02binary", "phong.frag": b"\x7fELF\x00\x00"}])
def test_interface_on_a_folder_without_readable_shaders_exits_2(tmp_path, files):
    for name, data in files.items():
        (tmp_path / name).write_bytes(data)
    got = _run("interface", "lighting-terms", tmp_path)
    assert got.exit_code == 2, got.output
    assert "could be read, so its interface was not examined" in " ".join(got.output.split())


@pytest.mark.parametrize("entries, why", [
    ({}, "it has no *.dist-info/METADATA"),
    ({"glgrade-1.0.dist-info/METADATA": "Name: other\n"}, "does not name the glgrade distribution"),
    ({"glgrade-1.0.dist-info/METADATA": "Name: glgrade\n", "grader/__init__.py": ""}, "it lacks grader/cli.py"),
    ({"glgrade-1.0.dist-info/METADATA": "Name: glgrade\n", "grader/__init__.py": "", "grader/cli.py": ""},
     "does not carry the lab lighting-terms"),
])
def test_gradescope_package_refuses_what_is_not_a_glgrade_wheel(tmp_path, entries, why):
    wheel = tmp_path / "glgrade-1.0-py3-none-any.whl"
    with zipfile.ZipFile(wheel, "w") as zf:
        for name, text in entries.items():
            zf.writestr(name, text)
    got = _run("gradescope-package", "lighting-terms", "-o", tmp_path / "autograder.zip", "--wheel", wheel)
    assert got.exit_code == 2 and why in " ".join(got.output.split()), got.output
    assert not (tmp_path / "autograder.zip").exists()


def test_a_wheel_that_is_not_a_zip_is_refused(tmp_path):
    wheel = tmp_path / "glgrade-1.0-py3-none-any.whl"
    wheel.write_bytes(b"not a zip")
    got = _run("gradescope-package", "lighting-terms", "-o", tmp_path / "a.zip", "--wheel", wheel)
    assert got.exit_code == 2 and "not a readable zip file" in got.output
