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
from ..model.message import NOTHING, Message, joined, say, sayn
from ..model.result import Diagnosis

TERM_NAMES = {
    "full": say("the full lighting"),
    "ambient": say("the ambient term"),
    "diffuse": say("the diffuse term"),
    "specular": say("the specular term"),
    "emission": say("the emission term"),
}

GEOMETRY_HINT = say("check the vertex transform: {code}",
                    code="gl_Position = Pmatrix * VMmatrix * vec4(position, 1.0)")
NAN_HINT = say(
    "look for normalize() of a zero-length vector, a division by a zero length "
    "or distance, or pow() of a negative base"
)
# With at most this many failing pixels, the message counts them and says where they are.
FEW_PIXELS = 20
CONFIDENCE_WORDS = {"exact": say("It looks exactly like this mistake"), "resembles": say("It resembles this mistake")}


def term_name(term) -> Message:
    """A check's term in words (a term glgrade does not name is said as it is)."""
    return TERM_NAMES.get(term) or say("{term}", term=str(term))


def level(x: float) -> Message:
    v = x * 255
    return say("{v:.0f}/255", v=v) if v >= 10 or abs(v - round(v)) < 0.05 else say("{v:.1f}/255", v=v)


def percent(x: float) -> Message:
    """A fraction as a percentage that never rounds a non-zero fraction to "0.0%"."""
    p = 100.0 * x
    if p == 0.0:
        return say("0%")
    if p < 0.1:
        return say("{p:.2g}%", p=p)
    return say("{p:.1f}%", p=p)


def _pixels(n: int) -> Message:
    return sayn("{n:,} pixel", "{n:,} pixels", n)


def limits_exceeded(m: dict, tol: Tolerance) -> list[Message]:
    """The thresholds the comparison went past, as phrases."""
    out = []
    if m.get("max_error", 0.0) > tol.max:
        out.append(say("the largest allowed error is {limit}", limit=level(tol.max)))
    if m.get("bad_fraction", 0.0) > tol.bad_fraction:
        allowed = int(tol.bad_fraction * m.get("compared_pixels", 0))
        out.append(say("at most {pixels} ({share}) may differ by more than {threshold}", pixels=_pixels(allowed),
                       share=percent(tol.bad_fraction), threshold=level(tol.pixel)))
    if m.get("mean_error", 0.0) > tol.mean:
        out.append(say("the mean error is {mean}, the limit {limit}", mean=level(m["mean_error"]),
                       limit=level(tol.mean)))
    return out


def places_phrase(places: list[dict]) -> Message:
    """ "on the shadow terminator" / "on an edge or silhouette and at x=3, y=4" for a few pixels."""
    groups: dict[str, list[dict]] = {}
    for p in places:
        groups.setdefault(p.get("place") or "", []).append(p)
    named = [(len(v), k) for k, v in groups.items() if k]
    loose = groups.get("", [])
    if len(named) == 1 and not loose:  # all in one place: "on the shadow terminator"
        return say("on {place}", place=_place(named[0][1]))
    parts = [say("{n} on {place}", n=n, place=_place(k)) for n, k in named]
    if loose:
        at = joined([say("x={x} y={y}", x=p["x"], y=p["y"]) for p in loose[:3]], ", ")
        parts.append(say("{n} at {at}, ...", n=len(loose), at=at) if len(loose) > 3
                     else say("{n} at {at}", n=len(loose), at=at))
    return say("({parts})", parts=joined(parts, "; "))


def _place(name: str) -> Message:
    """A region's name (grading/scene_state.py's regions) as a phrase."""
    return say(name)


def difference_sentence(cmp: Comparison, what, tol: Tolerance, places: Optional[list[dict]],
                        how=None) -> Message:
    """``what``: the term in words (a Message); ``how``: how the picture differs
    (grading/scene_state.py's describe_difference), said after the figures when many pixels
    differ or the mean alone failed."""
    m = cmp.metrics
    n_bad = int(m.get("bad_pixels", round(m.get("bad_fraction", 0.0) * m.get("compared_pixels", 0))))
    limits = limits_exceeded(m, tol)
    # The limits matter when the check fails narrowly: a few pixels, or the mean or the largest
    # error alone (too few pixels over the threshold to fail on their share).
    narrow = n_bad <= FEW_PIXELS or m.get("bad_fraction", 0.0) <= tol.bad_fraction
    why = say(" ({limits})", limits=joined(limits, "; ")) if limits and narrow else NOTHING
    how = say("; {how}", how=how) if how else NOTHING
    if places and n_bad <= FEW_PIXELS:
        return sayn("In {what}, {pixels} {places} differs from the reference by up to {err}{why}; they are marked "
                    "in the report's pictures.",
                    "In {what}, {pixels} {places} differ from the reference by up to {err}{why}; they are marked "
                    "in the report's pictures.", n_bad,
                    what=what, pixels=_pixels(n_bad), places=places_phrase(places), err=level(m["max_error"]),
                    why=why)
    if n_bad == 0:
        return say("{what!u} differs from the reference by {mean} on average{why}{how}.", what=what,
                   mean=level(m["mean_error"]), why=why, how=how)
    return say("{what!u} differs from the reference on {pixels} of {compared:,} compared ({share}), by up to "
               "{err}{why}{how}.", what=what, pixels=_pixels(n_bad), compared=m["compared_pixels"],
               share=percent(m["bad_fraction"]), err=level(m["max_error"]), why=why, how=how)


# Findings that leave a program's colours undefined in GLSL (grading/lighting.py: no check
# of that program is judged on its picture, which would be the driver's).
UNDEFINED_KINDS = ("unwritten-output", "unwritten-input")


def check_message(cmp: Comparison, check: CheckSpec, diagnoses: list[Diagnosis],
                  findings: tuple[Finding, ...] = (), places: Optional[list[dict]] = None,
                  alpha_differs: bool = False, geometry_hint: Message = GEOMETRY_HINT, how=None,
                  nan_cause: Optional[Message] = None) -> Message:
    """``geometry_hint``: the vertex transform in the student's interface (glgrade's by default);
    ``how``: how the picture differs, for difference_sentence; ``nan_cause``: what likely made
    the NaN pixels (its English is the metric ``nonfinite_cause``)."""
    m = cmp.metrics
    what = term_name(check.term)
    tol = check.tolerance
    refused = [_said(f) for f in findings if f.kind == "draw-refused"]
    if cmp.verdict == "geometry" and refused:
        # Nothing drawn because GL would not draw: no word about the transform, which never ran.
        return say("{refused} So {what} was not compared.", refused=refused[0], what=what)
    if cmp.verdict == "geometry":
        empty = [_said(f) for f in findings if f.kind == "empty"]
        body = say("The shape drawn differs from the reference on {share} of its pixels, so {what} was not "
                   "compared; {hint}.", share=percent(m["coverage_mismatch"]), what=what, hint=geometry_hint)
        return joined([empty[0], body]) if empty else body
    if cmp.verdict == "too-few-pixels":
        return say("Not graded: the lab's scene {scene} leaves only {pixels} pixels to compare (at least {needed:.0f} "
                   "are needed), so this check cannot tell right from wrong. This is a fault of the lab, not of your "
                   "shaders; your teacher has to fix the scene.", scene=check.scene, pixels=m["reference_pixels"],
                   needed=m["min_compared_pixels"])
    unwritten = [_said(f) for f in findings if f.kind in ("unwritten-output", "unwritten-input", "unprovided-uniform")]
    if cmp.verdict == "undefined":
        return joined(unwritten + [say("So the colours this check compares are undefined (drivers draw different "
                                       "things there), and {what} is not judged until that is fixed.", what=what)])
    if cmp.verdict == "nan-output":
        cause = nan_cause or (say("{cause}", cause=m["nonfinite_cause"]) if m.get("nonfinite_cause") else NAN_HINT)
        at = m.get("nonfinite_at")
        where = say(" (the first at x={x}, y={y})", x=at[0], y=at[1]) if at else NOTHING
        body = say("Your shader writes NaN or Inf on {pixels} pixels{where} of scene {scene}; likely cause: {cause}.",
                   pixels=m["nonfinite_pixels"], where=where, scene=check.scene, cause=cause)
        return joined(unwritten + [body])
    if cmp.passed:
        if alpha_differs:
            return say("{what!u} matches the reference (largest error {err:.1f}/255 in R, G, B); the alpha differs "
                       "and is judged on its own.", what=what, err=m["max_error"] * 255)
        return say("{what!u} matches the reference (largest error {err:.1f}/255).", what=what,
                   err=m["max_error"] * 255)
    sentences = unwritten + [_said(f) for f in findings if f.kind in ("black", "constant")]
    if len(sentences) == len(unwritten):  # a black or flat picture already says how it differs
        sentences.append(difference_sentence(cmp, what, tol, places, how))
    evidenced = {f.evidence.get("mutant") for f in findings if f.kind == "unprovided-uniform"}
    if not diagnoses:
        # No mistake named: what probing and fitting measured says where to look.
        sentences += [_said(f) for f in findings if f.kind in ("input-sensitivity", "fitted-model")][:2]
    if diagnoses:
        d = diagnoses[0]
        if d.confidence is None:
            # Recognised by behaviour (probing, fitting): its message says what was measured.
            sentences.append(_said(d))
        elif not explains_picture(findings) or d.id in evidenced:
            sentences.append(say("{confidence}: {mistake}", confidence=CONFIDENCE_WORDS[d.confidence],
                                 mistake=_said(d)))
    return joined(sentences)


def _said(item) -> Message:
    """A finding's or diagnosis's sentence as a message (its text, else its English as it is)."""
    return item.text if item.text is not None else say("{text}", text=item.message)
