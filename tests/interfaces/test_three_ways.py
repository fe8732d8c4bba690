"""The same lighting written three ways (glgrade, learnopengl, gl-compat) gets the same verdicts.

Graded the way ``glgrade check --interface`` grades: in a worker process
(gl-compat needs a compatibility-profile context of its own).  Each
convention's shaders are hand-written in that convention's style; the faulty
ones differ from the correct ones by the one mistake their folder names.
"""
from pathlib import Path

import pytest

from grader.io.labs import load_lab
from grader.io.profiles import with_interface
from grader.isolation.sandbox import grade_in_child
from grader.model.request import GradingRequest, WorkerLimits

HERE = Path(__file__).parent
LAB = HERE / "labs" / "point-light-terms"
CONVENTIONS = ("glgrade", "learnopengl", "gl-compat")


def _verdicts(convention: str, variant: str) -> dict[str, bool]:
    lab = with_interface(load_lab(LAB), convention)
    result = grade_in_child(GradingRequest.of(lab, diagnose=False, limits=WorkerLimits(timeout=120)),
                            HERE / "shaders" / convention / variant)
    assert not [e for e in result.errors if e.id not in ("interface-mismatch",)], result.errors
    return {c.id: c.passed for c in result.checks}


@pytest.fixture(scope="module")
def verdicts():
    return {(c, v): _verdicts(c, v) for c in CONVENTIONS for v in ("correct", "attenuation-missing")}


def test_correct_lighting_passes_every_check_in_every_convention(verdicts):
    for convention in CONVENTIONS:
        assert verdicts[(convention, "correct")] == dict.fromkeys(
            ("ambient", "diffuse", "specular", "full", "ellipsoid"), True), convention


def test_the_same_mistake_fails_the_same_checks_in_every_convention(verdicts):
    # Without attenuation every term lit by the point light is too bright; the
    # ellipsoid's light has none (kc 1, kl = kq = 0), so it still passes.
    expected = {"ambient": False, "diffuse": False, "specular": False, "full": False, "ellipsoid": True}
    for convention in CONVENTIONS:
        assert verdicts[(convention, "attenuation-missing")] == expected, convention


def test_unclamped_diffuse_reads_the_same_in_eye_space_with_or_without_built_in_state():
    # Only where the ambient lights the back does a negative diffuse show: the
    # term on its own is clamped to 0 at the end, as the reference's is.
    expected = {"ambient": True, "diffuse": True, "specular": True, "full": False, "ellipsoid": False}
    assert _verdicts("glgrade", "diffuse-unclamped") == expected
    assert _verdicts("gl-compat", "diffuse-unclamped") == expected


@pytest.mark.slow
@pytest.mark.parametrize("variant, stage, file", [("endless-loop", "fragment", "phong.frag"),
                                                  ("endless-loop-vertex", "vertex", "phong.vert")])
def test_an_endless_loop_reading_built_in_state_is_too_slow_in_seconds(variant, stage, file):
    """Under gl-compat too, the pace sample tells a runaway shader long before the time limit
    (its sample draw is timed without the Python-side calls that set the built-in state)."""
    import time

    lab = with_interface(load_lab(LAB), "gl-compat")
    t0 = time.monotonic()
    result = grade_in_child(GradingRequest.of(lab, diagnose=False, limits=WorkerLimits(timeout=120)),
                            HERE / "shaders" / "gl-compat" / variant)
    assert time.monotonic() - t0 < 60, "the verdict must not wait for the time limit"
    (err,) = result.errors
    assert (err.id, err.stage, err.file) == ("too-slow", stage, file)
    first = lab.visible_checks()[0]
    assert f"check {first.id} (scene {first.scene})" in err.message and "times slower than the reference" in err.message
    assert [c.id for c in result.checks] == [c.id for c in lab.visible_checks()]
    assert all(not c.passed and c.message.startswith("not graded") for c in result.checks)
