"""Two GradingSessions, one after the other, on the suite's one real EGL context.

``close()`` releases a session's scene renderers; moderngl still held the
last one's framebuffer as the context's bound framebuffer and bound that
deleted name again when the next session made its first framebuffer, which
left GL_INVALID_OPERATION pending for the next session's first error check.
"""
from __future__ import annotations

from pathlib import Path

from grader.grading.session import GradingSession
from grader.io.labs import find_lab
from grader.model.request import GradingRequest

ROOT = Path(__file__).resolve().parents[2]
CORRECT = ROOT / "examples" / "submissions" / "phong-correct"


def _verdicts(result):
    return result.score, [(c.id, c.passed) for c in result.checks], [v.id for v in result.errors]


def test_a_session_after_another_ones_close_starts_without_a_pending_gl_error(ctx):
    lab = find_lab("lighting-terms")
    assert ctx.error == "GL_NO_ERROR"  # reading the error also clears what an earlier test might have left
    first = GradingSession(ctx, disk_cache=False)
    graded_first = first.grade(GradingRequest.of(lab), CORRECT)
    first.close()
    assert ctx.error == "GL_NO_ERROR"

    second = GradingSession(ctx, disk_cache=False)
    second.scene_state(lab.checks[0].scene)  # its framebuffers: where moderngl re-bound the deleted one
    assert ctx.error == "GL_NO_ERROR"
    graded_second = second.grade(GradingRequest.of(lab), CORRECT)
    assert ctx.error == "GL_NO_ERROR"
    assert _verdicts(graded_second) == _verdicts(graded_first) and graded_second.passed
    second.close()
    third = GradingSession(ctx, disk_cache=False)  # and once more, after a close that followed a grade
    third.scene_state(lab.checks[-1].scene)
    assert ctx.error == "GL_NO_ERROR"
    third.close()
