"""How a spot light fades towards its cone's edge: the registered fall-off models.

A course's spot may fade otherwise than OpenGL's fixed function (a hard edge, a
smoothstep or a linear ramp between an inner and an outer cone).  Each model is one
``SpotFalloff``: the formula as a course writes it (said to the teacher and the
student), the spot quantities its courses read, the same factor in GLSL (which the
reference shaders are given: io/shaders.py writes ``spotFade`` from this registry) and
in float64 NumPy (the oracle's and the diagnosis' equation).  A light carries the name
of the model it is drawn with (``Light.spot_falloff``), so the reference, its caches
and the oracle all see the same fade; a new model is one more entry here.

Angles are the scene's: degrees in a ``Light``, radians where a formula says
``outer`` and ``inner``.  ``s`` is the spot cosine, dot(-l, normalize(spotDirection)).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Optional

import numpy as np

# The share of the outer cone's angle that is the inner cone, where a course's spot fades
# between two cones and the scene gives no inner cone of its own (fit_scene): LearnOpenGL's
# chapter pairs 12.5 with 17.5 degrees (0.71), three.js's penumbra defaults to 0 and its
# examples use 0.2-0.5 of the angle (0.8-0.5).  3/4 leaves a fade a quarter of the cone wide,
# wide enough to see on every spot scene of the built-in labs (25-degree cones: 6.25 degrees).
INNER_CONE_SHARE = 0.75


def _inside(s, cos_outer, value):
    return np.where(s < cos_outer, 0.0, value)


def _ramp(s, cos_outer, cos_inner):
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.clip((s - cos_outer) / (cos_inner - cos_outer), 0.0, 1.0)


def _fixed_function(s, outer, inner, exponent):
    with np.errstate(invalid="ignore", divide="ignore"):
        return _inside(s, np.cos(outer), np.power(np.maximum(s, 0.0), exponent))


def _hard_edge(s, outer, inner, exponent):
    return _inside(s, np.cos(outer), 1.0)


def _smoothstep(s, outer, inner, exponent):
    t = _ramp(s, np.cos(outer), np.cos(inner))
    return t * t * (3.0 - 2.0 * t)


def _linear_cosine(s, outer, inner, exponent):
    return _ramp(s, np.cos(outer), np.cos(inner))


def _linear_angle(s, outer, inner, exponent):
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.clip((outer - np.arccos(np.clip(s, -1.0, 1.0))) / (outer - inner), 0.0, 1.0)


@dataclass(frozen=True)
class SpotFalloff:
    """One way a spot fades; see the module docstring.

    ``glsl`` is the factor as a GLSL expression of ``s``, ``cosOuter``, ``cosInner``,
    ``outer``, ``inner`` (radians) and ``exponent``; the reference model's is empty, since
    lighting.glsl's own lines draw it (unchanged, so OpenGL's spot stays as it was drawn).
    ``agrees_when``: the light fields on which this model draws as the reference model
    does unchanged (a hard edge is OpenGL's with exponent 0); ``None``: on no spot light.
    ``hard_edge``: the factor jumps at the cutoff (a decision the don't-care mask knows).
    """

    name: str
    formula: str  # as the course writes it: s = dot(-L, spotDirection), the cones' cosines
    reads: tuple[str, ...]  # the spot quantities a course of this model is given
    glsl: str
    fade: Callable  # fade(s, outer, inner, exponent) in float64, angles in radians
    reference: bool = False
    agrees_when: Optional[tuple[tuple[str, float], ...]] = ()
    hard_edge: bool = False

    @property
    def inner_cone(self) -> bool:
        return "light.spot_inner_cutoff" in self.reads

    @property
    def number(self) -> int:
        """The model's number in the reference shaders (its place in SPOT_FALLOFFS; OpenGL's is 0)."""
        return list(SPOT_FALLOFFS).index(self.name)


_CONE = ("light.spot_direction", "light.spot_cutoff")
_SOFT = _CONE + ("light.spot_inner_cutoff",)
SPOT_FALLOFFS = {f.name: f for f in (
    SpotFalloff("fixed-function", "pow(s, exponent) inside the cutoff, 0 outside (OpenGL's)",
                _CONE + ("light.spot_exponent",), "", _fixed_function, reference=True, hard_edge=True),
    SpotFalloff("hard-edge", "1 inside the cutoff, 0 outside", _CONE, "s < cosOuter ? 0.0 : 1.0", _hard_edge,
                agrees_when=(("spot_exponent", 0.0),), hard_edge=True),
    SpotFalloff("smoothstep", "smoothstep(cos(cutoff), cos(inner), s)", _SOFT, "smoothstep(cosOuter, cosInner, s)",
                _smoothstep, agrees_when=None),
    SpotFalloff("linear-cosine", "clamp((s - cos(cutoff)) / (cos(inner) - cos(cutoff)), 0, 1)", _SOFT,
                "clamp((s - cosOuter) / (cosInner - cosOuter), 0.0, 1.0)", _linear_cosine, agrees_when=None),
    SpotFalloff("linear-angle", "clamp((cutoff - acos(s)) / (cutoff - inner), 0, 1)", _SOFT,
                "clamp((outer - acos(clamp(s, -1.0, 1.0))) / (outer - inner), 0.0, 1.0)", _linear_angle,
                agrees_when=None),
)}
REFERENCE_FALLOFF = next(f.name for f in SPOT_FALLOFFS.values() if f.reference)
assert SPOT_FALLOFFS[REFERENCE_FALLOFF].number == 0, "the reference shaders' own spot is model 0"


def inner_cutoff(light) -> float:
    """The inner cone of ``light`` in degrees: its own, else its cutoff (a cone with no fade band)."""
    return float(light.spot_cutoff if light.spot_inner_cutoff is None else light.spot_inner_cutoff)


def spot_factor(light, s: np.ndarray) -> np.ndarray:
    """The spot factor of ``light`` (a spot) at spot cosines ``s``, as the reference draws it.

    A fade between two cones needs the inner one: without it the two edges would be one,
    where GLSL's smoothstep is undefined (glgrade draws 0, the formula here would give 1), so
    such a light is refused, not drawn (the scene loader and fit_scene always give one)."""
    model = SPOT_FALLOFFS[light.spot_falloff]
    if model.inner_cone and light.spot_inner_cutoff is None:
        raise ValueError(f"a spot that fades by {model.name} needs its inner cone (spot_inner_cutoff)")
    return model.fade(
        s, np.radians(float(light.spot_cutoff)), np.radians(inner_cutoff(light)), float(light.spot_exponent))


# The reference's names for what the fade of light i needs beyond OpenGL's fields: glgrade's
# own, outside every interface (no profile maps them, no student is given them).
FADE_UNIFORMS = (("spot_falloff", "glgradeSpotFalloff", "int"), ("spot_inner_cutoff", "glgradeSpotInnerCutoff",
                                                                  "float"))


def spot_fades_glsl(max_lights: int) -> str:
    """The GLSL the reference shaders are given for every model but OpenGL's: lighting.glsl's
    ``SPOT_FADE(i, s, spot)`` is the spot factor of light i, ``spot`` (OpenGL's) for model 0."""
    (_, falloff, _), (_, inner, _) = FADE_UNIFORMS
    cases = "".join(f"    if (model == {f.number})  // {f.name}\n        return {f.glsl};\n"
                    for f in SPOT_FALLOFFS.values() if not f.reference)
    return (f"uniform int {falloff}[{max_lights}];\n"
            f"uniform float {inner}[{max_lights}];\n"
            "float spotFade(int model, float s, float outer, float inner, float exponent, float openGL)\n"
            "{\n"
            "    if (model == 0)\n"
            "        return openGL;\n"
            "    float cosOuter = cos(outer);\n"
            "    float cosInner = cos(inner);\n"
            f"{cases}"
            "    return openGL;\n"
            "}\n"
            f"#define SPOT_FADE(i, s, spot) spotFade({falloff}[i], s, radians(lights[i].spotCutoff), "
            f"radians({inner}[i]), lights[i].spotExponent, spot)\n")
