"""One plain sentence per check result: what is right or wrong, in a student's words.

The order is the order of truth: an image-level finding (black, one flat
colour, an input never written) first, since it explains the picture; then
what differs, with counts and places when few pixels do; a known mistake
last, worded by how well its render explains the student's ("looks exactly
like", "resembles").
"""
from __future__ import annotations

from typing import Optional

from ..compare.metrics import Comparison
from ..model.findings import Finding, explains_picture
from ..model.lab import CheckSpec, Tolerance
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
# With at most this many failing pixels, the message counts them and says where they are.
FEW_PIXELS = 20
CONFIDENCE_WORDS = {"exact": "It looks exactly like this mistake", "resembles": "It resembles this mistake"}


def level(x: float) -> str:
    v = x * 255
    return f"{v:.0f}/255" if v >= 10 or abs(v - round(v)) < 0.05 else f"{v:.1f}/255"


def percent(x: float) -> str:
    """A fraction as a percentage that never rounds a non-zero fraction to "0.0%"."""
    p = 100.0 * x
    if p == 0.0:
        return "0%"
    if p < 0.1:
        return f"{p:.2g}%"
    return f"{p:.1f}%"


def _pixels(n: int) -> str:
    return f"{n:,} pixel" + ("" if n == 1 else "s")


def limits_exceeded(m: dict, tol: Tolerance) -> list[str]:
    """The thresholds the comparison went past, as phrases."""
    out = []
    if m.get("max_error", 0.0) > tol.max:
        out.append(f"the largest allowed error is {level(tol.max)}")
    if m.get("bad_fraction", 0.0) > tol.bad_fraction:
        allowed = int(tol.bad_fraction * m.get("compared_pixels", 0))
        out.append(f"at most {_pixels(allowed)} ({percent(tol.bad_fraction)}) may differ by more than {level(tol.pixel)}")
    if m.get("mean_error", 0.0) > tol.mean:
        out.append(f"the mean error is {level(m['mean_error'])}, the limit {level(tol.mean)}")
    return out


def places_phrase(places: list[dict]) -> str:
    """ "on the shadow terminator" / "on an edge or silhouette and at x=3, y=4" for a few pixels."""
    groups: dict[str, list[dict]] = {}
    for p in places:
        groups.setdefault(p.get("place") or "", []).append(p)
    parts = [f"{len(v)} on {k}" for k, v in groups.items() if k]
    loose = groups.get("", [])
    if loose:
        at = ", ".join(f"x={p['x']} y={p['y']}" for p in loose[:3]) + (", ..." if len(loose) > 3 else "")
        parts.append(f"{len(loose)} at {at}")
    if len(parts) == 1 and parts[0].startswith(f"{len(places)} on "):
        return parts[0][len(f"{len(places)} "):]  # all in one place: "on the shadow terminator"
    return "(" + "; ".join(parts) + ")"


def difference_sentence(cmp: Comparison, what: str, tol: Tolerance, places: Optional[list[dict]],
                        how: str = "") -> str:
    """``how``: how the picture differs (grading/scene_state.py's describe_difference), said
    after the figures when many pixels differ or the mean alone failed."""
    m = cmp.metrics
    n_bad = int(m.get("bad_pixels", round(m.get("bad_fraction", 0.0) * m.get("compared_pixels", 0))))
    limits = limits_exceeded(m, tol)
    # The limits matter when the check fails narrowly: a few pixels, or the mean or the largest
    # error alone (too few pixels over the threshold to fail on their share).
    narrow = n_bad <= FEW_PIXELS or m.get("bad_fraction", 0.0) <= tol.bad_fraction
    why = f" ({'; '.join(limits)})" if limits and narrow else ""
    how = f"; {how}" if how else ""
    if places and n_bad <= FEW_PIXELS:
        return (f"In {what}, {_pixels(n_bad)} {places_phrase(places)} differ{'s' if n_bad == 1 else ''} from the "
                f"reference by up to {level(m['max_error'])}{why}; they are marked in the report's pictures.")
    if n_bad == 0:
        return f"{what.capitalize()} differs from the reference by {level(m['mean_error'])} on average{why}{how}."
    return (f"{what.capitalize()} differs from the reference on {_pixels(n_bad)} of {m['compared_pixels']:,} "
            f"compared ({percent(m['bad_fraction'])}), by up to {level(m['max_error'])}{why}{how}.")


# Findings that leave a program's colours undefined in GLSL (grading/lighting.py: no check
# of that program is judged on its picture, which would be the driver's).
UNDEFINED_KINDS = ("unwritten-output", "unwritten-input")


def check_message(cmp: Comparison, check: CheckSpec, diagnoses: list[Diagnosis],
                  findings: tuple[Finding, ...] = (), places: Optional[list[dict]] = None,
                  alpha_differs: bool = False, geometry_hint: str = GEOMETRY_HINT, how: str = "") -> str:
    """``geometry_hint``: the vertex transform in the student's interface (glgrade's by default);
    ``how``: how the picture differs, for difference_sentence."""
    m = cmp.metrics
    what = TERM_NAMES.get(check.term, check.term)
    tol = check.tolerance
    refused = [f.message for f in findings if f.kind == "draw-refused"]
    if cmp.verdict == "geometry" and refused:
        # Nothing drawn because GL would not draw: no word about the transform, which never ran.
        return f"{refused[0]} So {what} was not compared."
    if cmp.verdict == "geometry":
        empty = [f.message for f in findings if f.kind == "empty"]
        lead = f"{empty[0]} " if empty else ""
        return (f"{lead}The shape drawn differs from the reference on {percent(m['coverage_mismatch'])} of its "
                f"pixels, so {what} was not compared; {geometry_hint}.")
    if cmp.verdict == "too-few-pixels":
        return (f"Not graded: the lab's scene {check.scene} leaves only {m['reference_pixels']} pixels to compare "
                f"(at least {m['min_compared_pixels']:.0f} are needed), so this check cannot tell right from wrong. "
                "This is a fault of the lab, not of your shaders; your teacher has to fix the scene.")
    unwritten = [f.message for f in findings if f.kind in ("unwritten-output", "unwritten-input", "unprovided-uniform")]
    if cmp.verdict == "undefined":
        return " ".join(unwritten + [f"So the colours this check compares are undefined (drivers draw different "
                                     f"things there), and {what} is not judged until that is fixed."])
    if cmp.verdict == "nan-output":
        cause = m.get("nonfinite_cause") or NAN_HINT
        at = m.get("nonfinite_at")
        where = f" (the first at x={at[0]}, y={at[1]})" if at else ""
        lead = " ".join(unwritten) + " " if unwritten else ""
        return lead + (f"Your shader writes NaN or Inf on {m['nonfinite_pixels']} pixels{where} of scene "
                f"{check.scene}; likely cause: {cause}.")
    if cmp.passed:
        text = f"{what.capitalize()} matches the reference (largest error {m['max_error'] * 255:.1f}/255)."
        if alpha_differs:
            text = text[:-2] + " in R, G, B); the alpha differs and is judged on its own."
        return text
    sentences = unwritten + [f.message for f in findings if f.kind in ("black", "constant")]
    if len(sentences) == len(unwritten):  # a black or flat picture already says how it differs
        sentences.append(difference_sentence(cmp, what, tol, places, how))
    evidenced = {f.evidence.get("mutant") for f in findings if f.kind == "unprovided-uniform"}
    if not diagnoses:
        # No mistake named: what probing and fitting measured says where to look.
        sentences += [f.message for f in findings if f.kind in ("input-sensitivity", "fitted-model")][:2]
    if diagnoses:
        d = diagnoses[0]
        if d.confidence is None:
            # Recognised by behaviour (probing, fitting): its message says what was measured.
            sentences.append(d.message)
        elif not explains_picture(findings) or d.id in evidenced:
            sentences.append(f"{CONFIDENCE_WORDS[d.confidence]}: {d.message}")
    return " ".join(sentences)
