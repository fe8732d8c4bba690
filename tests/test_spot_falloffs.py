"""The fall-off models' NumPy (grader/model/spots.py) against their formulas worked by hand.

The oracle tests hold the reference's GLSL to this NumPy on real renders
(tests/oracles/test_numpy_phong.py); here the NumPy itself is held to values
computed without it, at the cones and between them, so that a slip in a model
cannot hide by being made the same way in both."""
from __future__ import annotations

import math

import numpy as np
import pytest

from grader.model.scene import Light
from grader.model.spots import INNER_CONE_SHARE, REFERENCE_FALLOFF, SPOT_FALLOFFS, inner_cutoff, spot_factor

OUTER, INNER = 25.0, 15.0


def _spot(falloff: str, exponent: float = 0.0, inner=INNER) -> Light:
    return Light(position=(0.0, 0.0, 0.0, 1.0), spot_direction=(0.0, 0.0, -1.0), spot_cutoff=OUTER,
                 spot_exponent=exponent, spot_inner_cutoff=inner, spot_falloff=falloff)


def _cos(degrees: float) -> float:
    return math.cos(math.radians(degrees))


MID_COSINE = (_cos(OUTER) + _cos(INNER)) / 2  # halfway between the cones' cosines
QUARTER_COSINE = _cos(OUTER) + (_cos(INNER) - _cos(OUTER)) / 4
# (model, spot cosine, factor): the cones' own cosines, a point between, inside and outside.
CASES = [
    ("linear-cosine", MID_COSINE, 0.5),
    ("linear-cosine", QUARTER_COSINE, 0.25),
    ("smoothstep", MID_COSINE, 0.5),
    ("smoothstep", QUARTER_COSINE, 0.15625),  # 3t^2 - 2t^3 at t = 1/4
    ("linear-angle", _cos(20.0), 0.5),  # halfway in angle
    ("linear-angle", _cos(17.5), 0.75),
    ("hard-edge", _cos(24.0), 1.0),
    ("hard-edge", _cos(26.0), 0.0),
    ("fixed-function", _cos(10.0), _cos(10.0) ** 8),
    ("fixed-function", _cos(26.0), 0.0),
] + [(name, s, value) for name in ("linear-cosine", "smoothstep", "linear-angle")
     for s, value in ((_cos(OUTER + 1.0), 0.0), (_cos(INNER - 1.0), 1.0), (1.0, 1.0), (0.0, 0.0))]


@pytest.mark.parametrize("falloff, s, factor", CASES)
def test_a_model_fades_as_its_formula_says(falloff, s, factor):
    got = spot_factor(_spot(falloff, exponent=8.0), np.array([s]))
    np.testing.assert_allclose(got, [factor], rtol=0, atol=1e-12)


def test_every_course_model_has_its_glsl_and_opengl_s_is_the_reference_shaders_own():
    assert SPOT_FALLOFFS[REFERENCE_FALLOFF].number == 0 and SPOT_FALLOFFS[REFERENCE_FALLOFF].glsl == ""
    for f in SPOT_FALLOFFS.values():
        assert f.reference or f.glsl, f.name
        # A model that reads an inner cone writes it in its formula, and says so to the teacher.
        assert f.inner_cone == ("inner" in f.formula), f.name
        assert f.inner_cone == ("cosInner" in f.glsl or "inner" in f.glsl), f.name


def test_a_spot_with_no_inner_cone_has_a_cone_with_no_band():
    assert inner_cutoff(_spot("smoothstep", inner=None)) == OUTER
    assert 0.0 < INNER_CONE_SHARE < 1.0  # an inner cone strictly inside its cutoff: the fade divides by their gap


def test_the_reference_draws_with_the_fades_and_a_copy_of_it_is_written_without(tmp_path):
    """Grading's reference is given every model's GLSL; the reference submission (what glgrade
    validate grades as a student's) is written as a student writes it, reading none of the
    uniforms no interface sets."""
    from grader.diagnose.submission import write_reference_submission
    from grader.io.labs import find_lab
    from grader.io.shaders import reference_sources
    from grader.model.spots import FADE_UNIFORMS

    names = [name for _, name, _ in FADE_UNIFORMS]
    drawn = reference_sources("phong")[1].text
    assert all(name in drawn for name in names) and "#define SPOT_FADE(" in drawn
    assert all(f.glsl in drawn for f in SPOT_FALLOFFS.values() if not f.reference)
    folder = write_reference_submission(find_lab("lighting-terms"), tmp_path / "s", "half-vector-not-normalized")
    for path in folder.iterdir():
        text = path.read_text()
        assert not any(name in text for name in names) and "#define SPOT_FADE(" not in text, path.name


def test_a_soft_spot_without_its_inner_cone_is_refused_not_drawn_with_one_edge():
    import numpy as np
    from dataclasses import replace

    from grader.model.scene import Light
    from grader.model.spots import spot_factor

    soft = replace(Light(), position=(0.0, 0.0, 0.0, 1.0), spot_cutoff=30.0, spot_falloff="smoothstep",
                   spot_inner_cutoff=None)
    with pytest.raises(ValueError, match="inner cone"):
        spot_factor(soft, np.array([0.9, 1.0]))
    got = spot_factor(replace(soft, spot_inner_cutoff=20.0), np.array([1.0, 0.0]))
    assert got.tolist() == [1.0, 0.0]
