"""A fragment output that is not at location 0 (issue 24, item 9): the picture is read from
colour attachment 0, so such an output used to read as NaN and be diagnosed as `nan-output`
("look for normalize() of a zero-length vector")."""
from __future__ import annotations

import pytest

from grader.io.labs import find_lab
from grader.io.shaders import reference_sources
from grader.model.verdicts import VerdictKind
from grader.model.request import GradingRequest

LAB = find_lab("lighting-terms")


def _submission(tmp_path, declaration: str):
    vs, fs = reference_sources("phong")
    assert fs.text.count("out vec4 fragColour;") == 1
    (tmp_path / "phong.vert").write_text(vs.text)
    (tmp_path / "phong.frag").write_text(fs.text.replace("out vec4 fragColour;", declaration))
    return tmp_path


@pytest.mark.parametrize("declaration, at", [
    ("layout(location = 3) out vec4 fragColour;", "layout(location = 3)"),
    ("layout(location = 0, index = 1) out vec4 fragColour;", "layout(location = 0, index = 1)"),
])
def test_an_output_not_at_location_0_is_an_interface_mismatch_not_nan(tmp_path, grading, declaration, at):
    folder = _submission(tmp_path, declaration)
    line = (folder / "phong.frag").read_text().split("\n").index(declaration) + 1
    result = grading.grade(GradingRequest.of(LAB, include_hidden=False), folder)
    kinds = [v.id for v in result.errors]
    assert kinds == [VerdictKind.INTERFACE_MISMATCH], result.errors
    (verdict,) = result.errors
    assert f"the fragment output fragColour is at {at}" in verdict.message
    assert verdict.file == "phong.frag" and verdict.line == line and verdict.stage == "fragment"
    assert not any("NaN" in c.message for c in result.checks)
    assert result.score == 0


def test_an_output_at_location_0_by_layout_grades_as_before(tmp_path, grading):
    result = grading.grade(GradingRequest.of(LAB), _submission(tmp_path, "layout(location = 0) out vec4 fragColour;"))
    assert not result.errors and result.score == result.max_score
