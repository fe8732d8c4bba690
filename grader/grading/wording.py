"""One plain sentence per check result: what is right or wrong, in a student's words."""
from __future__ import annotations

from ..compare.metrics import Comparison
from ..model.lab import CheckSpec
from ..model.result import Diagnosis

TERM_NAMES = {
    "full": "the full lighting",
    "ambient": "the ambient term",
    "diffuse": "the diffuse term",
    "specular": "the specular term",
    "emission": "the emission term",
}

GEOMETRY_HINT = (
    "check the vertex transform: gl_Position = Pmatrix * VMmatrix * vec4(position, 1.0)"
)
NAN_HINT = (
    "look for normalize() of a zero-length vector, a division by a zero length "
    "or distance, or pow() of a negative base"
)


def check_message(cmp: Comparison, check: CheckSpec, diagnoses: list[Diagnosis],
                  geometry_hint: str = GEOMETRY_HINT) -> str:
    """``geometry_hint``: the vertex transform in the student's interface (glgrade's by default)."""
    m = cmp.metrics
    what = TERM_NAMES.get(check.term, check.term)
    if cmp.verdict == "geometry":
        return (f"The shape drawn differs from the reference on {m['coverage_mismatch']:.1%} of its pixels, "
                f"so {what} was not compared; {geometry_hint}.")
    if cmp.verdict == "too-few-pixels":
        return (f"Not graded: the lab's scene {check.scene} leaves only {m['reference_pixels']} pixels to compare "
                f"(at least {m['min_compared_pixels']:.0f} are needed), so this check cannot tell right from wrong. "
                "This is a fault of the lab, not of your shaders; your teacher has to fix the scene.")
    if cmp.verdict == "nan-output":
        cause = m.get("nonfinite_cause") or NAN_HINT
        at = m.get("nonfinite_at")
        where = f" (the first at x={at[0]}, y={at[1]})" if at else ""
        return (f"Your shader writes NaN or Inf on {m['nonfinite_pixels']} pixels{where} of scene "
                f"{check.scene}; likely cause: {cause}.")
    if cmp.passed:
        return f"{what.capitalize()} matches the reference (largest error {m['max_error'] * 255:.1f}/255)."
    sentence = (f"{what.capitalize()} differs from the reference on {m['bad_fraction']:.1%} of the compared pixels "
                f"(largest error {m['max_error'] * 255:.0f}/255).")
    if diagnoses:
        sentence += f" It looks like this mistake: {diagnoses[0].message}"
    return sentence
