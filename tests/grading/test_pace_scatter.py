"""A slow path everywhere but where the fixed pace sample is (issue 24, item 10) is too slow by
its speed, not a timeout whose marks depend on --timeout: a scattered sample no student can
predict follows the fixed one."""
from __future__ import annotations

import pytest

from grader.grading.pace import SEED_ENV, choose_sample
from grader.io.labs import find_lab
from grader.isolation.sandbox import grade_in_child
from grader.model.verdicts import VerdictKind

from .test_untrusted import FAULTY
from grader.model.request import GradingRequest, WorkerLimits

LAB = find_lab("lighting-terms")


@pytest.mark.slow
def test_a_loop_everywhere_but_the_fixed_sample_is_too_slow_not_a_timeout(tmp_path, grading, monkeypatch):
    first = LAB.visible_checks()[0]
    x, y, w, h = choose_sample(grading.scene_state(first.scene)).box
    # The box widened to llvmpipe's 8-pixel blocks: a block the box touches runs its loop for all its lanes.
    x0, y0, x1, y1 = x // 8 * 8, y // 8 * 8, -(-(x + w) // 8) * 8, -(-(y + h) // 8) * 8
    outside = f"!(gl_FragCoord.x >= {x0}.0 && gl_FragCoord.x < {x1}.0 && gl_FragCoord.y >= {y0}.0 && gl_FragCoord.y < {y1}.0)"
    frag = (FAULTY / "infinite-loop" / "phong.frag").read_text()
    assert "for (;;) {" in frag
    (tmp_path / "phong.vert").write_text((FAULTY / "infinite-loop" / "phong.vert").read_text())
    (tmp_path / "phong.frag").write_text(frag.replace("for (;;) {", f"for (int k = 0; {outside}; ++k) {{"))
    monkeypatch.setenv(SEED_ENV, "24")  # the worker's boxes, fixed for the test (any seed will do)
    # Far above the few seconds the sample draws take on a busy machine; the full draw they spare
    # takes longer (it timed out at 20 s before the scattered sample).
    result = grade_in_child(GradingRequest.of(LAB, limits=WorkerLimits(timeout=60.0)), tmp_path)
    assert [e.id for e in result.errors] == [VerdictKind.TOO_SLOW], result.errors
    assert f"check {first.id}" in result.errors[0].message and "fragment shader" in result.errors[0].message
