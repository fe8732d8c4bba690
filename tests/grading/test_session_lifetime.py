"""A warm session grading a class releases each student's programs after grading them.

A worker grades hundreds of submissions in one GradingSession: it must not keep every
student's GL program (and the vertex arrays its draws built) until it reaches its memory
limit, and a program built after a released one, which GL may give the same name, must
not be drawn through the released program's vertex arrays.
"""
from __future__ import annotations

from grader.diagnose.submission import write_reference_submission
from grader.io.labs import find_lab
from grader.model.request import GradingRequest


def _held_arrays(session) -> int:
    return sum(len(state.renderer._vaos) for state in session._scenes.values())


def test_students_programs_and_their_vertex_arrays_are_released(grading, tmp_path):
    lab = find_lab("lighting-terms")
    first = write_reference_submission(lab, tmp_path / "first", None)
    assert grading.grade(GradingRequest.of(lab, include_hidden=True, seed=1), first).passed
    held = _held_arrays(grading)
    assert not grading._student_programs
    for i in range(3):
        student = write_reference_submission(lab, tmp_path / f"s{i}", None)
        assert grading.grade(GradingRequest.of(lab, include_hidden=True, seed=1), student).passed
        assert _held_arrays(grading) == held  # the references' and mistakes' only, not the students'


def test_students_with_other_attribute_locations_one_after_another_draw_right(grading, tmp_path):
    """The same shaders with the attributes' locations swapped, graded in turn in one session:
    each program is drawn through vertex arrays of its own (were it handed another's, its
    positions would be read as normals and the shape would differ).  Mesa 22.3 does not give
    a released program's GL name to the next one at once, which GL allows; forget() in
    gl/render.py is what keeps a reused name from finding the old arrays."""
    lab = find_lab("lighting-terms")
    spec = lab.programs[0]
    plain = write_reference_submission(lab, tmp_path / "plain", None)
    swapped = write_reference_submission(lab, tmp_path / "swapped", None)
    vert = swapped / spec.vertex
    text = vert.read_text()
    assert "in vec3 position;" in text and "in vec3 normal;" in text
    vert.write_text(text.replace("in vec3 position;", "layout(location = 1) in vec3 position;")
                    .replace("in vec3 normal;", "layout(location = 0) in vec3 normal;"))
    plain_vert = plain / spec.vertex
    plain_vert.write_text(plain_vert.read_text().replace("in vec3 position;", "layout(location = 0) in vec3 position;")
                          .replace("in vec3 normal;", "layout(location = 1) in vec3 normal;"))
    for folder in (plain, swapped, plain, swapped):
        result = grading.grade(GradingRequest.of(lab, include_hidden=True, seed=1), folder)
        assert result.passed, [c.message for c in result.checks if not c.passed]
