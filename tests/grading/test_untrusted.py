"""Hostile and broken submissions each get a clear verdict, in a child process."""
from __future__ import annotations

from pathlib import Path

import pytest

from grader.io.labs import find_lab
from grader.isolation.sandbox import grade_in_child
from grader.model.request import GradingRequest, WorkerLimits

FAULTY = Path(__file__).resolve().parents[1] / "submissions" / "faulty"
LAB = find_lab("lighting-terms")


def _grade(name, timeout=30.0):
    return grade_in_child(GradingRequest.of(LAB, limits=WorkerLimits(timeout=timeout)), FAULTY / name)


def test_compile_error_has_stage_file_line_and_message():
    result = _grade("compile-error")
    (err,) = result.errors
    assert (err.id, err.stage, err.file, err.line) == ("compile-error", "fragment", "phong.frag", 8)
    assert "syntax error" in err.message
    assert result.score == 0 and all(not c.passed and "did not compile" in c.message for c in result.checks)
    assert not any(c.metrics for c in result.checks), "nothing may be rendered after a compile error"


def test_link_error_names_both_files_and_the_mismatch():
    (err,) = _grade("link-error").errors
    assert err.id == "link-error" and err.file == "phong.vert + phong.frag"
    assert "eyeNormal" in err.message and "=====" not in err.message


def test_nan_output_is_its_own_failure_with_a_hint():
    result = _grade("nan-output")
    assert [e.id for e in result.errors] == ["nan-output"]
    assert "normalize()" in result.errors[0].message and "sphere-directional" in result.errors[0].message
    assert all(not c.passed for c in result.checks)
    assert all("NaN" in c.message for c in result.checks)


def test_wrong_vertex_transform_is_geometry_not_lighting():
    result = _grade("wrong-transform")
    assert [e.id for e in result.errors] == ["geometry-mismatch"]
    assert all(c.metrics["coverage_mismatch"] > 0.5 for c in result.checks)
    assert all("vertex transform" in c.message for c in result.checks)


@pytest.mark.slow
def test_endless_loop_is_too_slow_in_seconds_and_names_the_check_and_stage():
    """One draw of it takes minutes; the sample comparison says so long before any time limit."""
    import time

    t0 = time.monotonic()
    result = _grade("infinite-loop", timeout=120.0)
    assert time.monotonic() - t0 < 60, "the verdict must not wait for the time limit"
    (err,) = result.errors
    assert (err.id, err.stage, err.file) == ("too-slow", "fragment", "phong.frag")
    first = LAB.visible_checks()[0]
    assert f"check {first.id} (scene {first.scene})" in err.message and "times slower than the reference" in err.message
    assert len(result.checks) == len(LAB.visible_checks())
    assert all(not c.passed and c.message.startswith("not graded") for c in result.checks)


@pytest.mark.slow
def test_a_shader_stuck_in_its_first_draw_still_times_out(tmp_path, monkeypatch):
    """What no sample catches (a loop only outside the sampled pixels) ends at the time limit.

    The scattered sample's boxes are random (grading/pace.py); the strip x < 12 holds about 2%
    of the covered pixels of two of the lab's scenes, so they catch it now and then: the seed
    fixes boxes that miss it (seed 1: no box of any visible check's scene reaches x < 12)."""
    from grader.grading.pace import SEED_ENV

    monkeypatch.setenv(SEED_ENV, "1")
    vert = (FAULTY / "infinite-loop" / "phong.vert").read_text()
    frag = (FAULTY / "infinite-loop" / "phong.frag").read_text()
    assert "for (;;) {" in frag
    (tmp_path / "phong.vert").write_text(vert)
    (tmp_path / "phong.frag").write_text(frag.replace("for (;;) {", "for (int k = 0; gl_FragCoord.x < 12.0; ++k) {"))
    result = grade_in_child(GradingRequest.of(LAB, limits=WorkerLimits(timeout=6.0)), tmp_path)
    assert [e.id for e in result.errors] == ["timeout"]
    assert all(not c.passed for c in result.checks)


@pytest.mark.slow
def test_preprocessor_bomb_cannot_hang_or_kill_the_grader():
    result = _grade("macro-bomb", timeout=8.0)
    assert [e.id for e in result.errors] in (["timeout"], ["crash"])
    assert result.score == 0 and len(result.checks) == len(LAB.visible_checks())


def test_missing_file_is_a_verdict(tmp_path):
    (tmp_path / "phong.vert").write_text((FAULTY / "compile-error" / "phong.vert").read_text())
    result = grade_in_child(GradingRequest.of(LAB, limits=WorkerLimits(timeout=30)), tmp_path)
    assert [e.id for e in result.errors] == ["missing-file"]
    assert "phong.frag" in result.errors[0].message


@pytest.mark.slow
@pytest.mark.parametrize("loop, stage", [("vertex-forever", "vertex"), ("fragment-forever", "fragment"),
                                         ("loop-two-billion", "fragment")])
def test_a_light_loop_that_llvmpipe_cuts_short_is_too_slow_not_a_slow_pass(loop, stage):
    """Loops with a light body draw the right picture on llvmpipe (which stops every loop
    after 65535 iterations), up to a second per 128-pixel draw.  The sample's 64 triangles
    weigh a vertex loop's work as the full draw does (with 4, the vertex ``for (;;)`` passed
    with full marks in 9 s); and with the JIT's optimisation passes off (GALLIVM_PERF=nopt)
    every such loop measures 18 times the reference or more (docs/threat-model.md), where
    before the 2e9 loop and the fragment ``for (;;)`` could come out under the limit of 10."""
    import time

    t0 = time.monotonic()
    result = grade_in_child(GradingRequest.of(LAB, limits=WorkerLimits(timeout=120.0)),
                            FAULTY.parent / "pace" / "glgrade" / loop)
    assert time.monotonic() - t0 < 30
    assert [(e.id, e.stage) for e in result.errors] == [("too-slow", stage)]
    assert result.score < result.max_score
