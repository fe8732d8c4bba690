"""Image-level findings of a failing lighting check: black, one flat colour.

These are said before any catalogue mistake, and when one holds no mistake
is named at all: a black image is "closer" to every mutant that darkens the
picture than to the reference, and explained by none of them.  Pure NumPy on
the compared pixels (both renders cover them, not don't-care); RGB only.
"""
from __future__ import annotations

import numpy as np

from ..compare.metrics import channel_max
from ..model.findings import Finding
from ..model.lab import Tolerance
from ..model.message import say

# The reference counts as lit where a pixel's brightest channel exceeds the check's
# per-pixel threshold; the student's image is black when none of its pixels does.
# A flat colour: every channel's range over the compared pixels is within the
# per-pixel threshold while the reference's shading spans at least FLAT_SPAN times it.
FLAT_SPAN = 4.0


def _level(x: float):
    return say("{v:.0f}/255", v=x * 255)


def _span(a: np.ndarray) -> float:
    """The largest range of a channel of (n, C) pixels (per channel over contiguous rows:
    numpy's reduction over the long axis of an (n, 3) array is slow)."""
    channels = np.ascontiguousarray(a.T)
    return float((channels.max(axis=1) - channels.min(axis=1)).max())


def _at(image: np.ndarray, index: np.ndarray) -> np.ndarray:
    """The pixels of an (H, W[, C]) image at flat indices ``index``, in order: a gather by
    index of whole pixels, several times faster than a boolean one of a channel slice."""
    return np.take(image.reshape((-1,) + image.shape[2:]), index, axis=0)


def picture_findings(student_rgb: np.ndarray, reference_rgb: np.ndarray, compare: np.ndarray,
                     tol: Tolerance, what, objects: np.ndarray | None = None) -> list[Finding]:
    """``what`` names the picture for the student ("the specular term", "the full lighting");
    ``objects`` (the probe's object id per pixel) lets "one flat colour" hold per object, as
    an unlit shader paints each object its own material colour."""
    index = np.flatnonzero(compare)
    if not len(index):
        return []
    s, r = _at(student_rgb, index), _at(reference_rgb, index)
    if not (np.isfinite(s).all() and np.isfinite(r).all()):
        return []
    s_bright, r_bright = channel_max(s), channel_max(r)
    lit = int((r_bright > tol.pixel).sum())
    n = len(s)
    if lit and float(s_bright.max()) <= tol.pixel:
        return [Finding(
            "black",
            say("Your image of {what} is black on all {n:,} compared pixels, where the reference's is lit on "
                "{lit:,} of them (up to {level}): your shader adds no light to {what} in this scene.", what=what,
                n=n, lit=lit, level=_level(float(r_bright.max()))),
            {"compared_pixels": n, "reference_lit_pixels": lit, "student_max": float(s_bright.max()),
             "reference_max": float(r_bright.max())})]
    ids = _at(objects, index) if objects is not None else np.zeros(len(s), dtype=int)
    groups = [ids == i for i in np.unique(ids)]
    if len(groups) == 1:  # one object: every compared pixel, without a copy
        s_span, r_span = _span(s), _span(r)
    else:
        s_span = max(_span(s[g]) for g in groups)
        r_span = max(_span(r[g]) for g in groups)
    if s_span <= tol.pixel and r_span >= FLAT_SPAN * tol.pixel:
        if len(groups) == 1:
            colour = tuple(round(float(c) * 255) for c in s.mean(axis=0))
            flat = say("one flat colour, RGB {r}/{g}/{b} of 255, on every compared pixel", r=colour[0], g=colour[1],
                       b=colour[2])
        else:
            flat = say("one flat colour on each of its {n} objects", n=len(groups))
        return [Finding(
            "constant",
            say("Your image of {what} is {flat}, while the reference's shading varies by up to {level}: your colour "
                "does not change across a surface, so it depends on neither the normal nor the position.", what=what,
                flat=flat, level=_level(r_span)),
            {"compared_pixels": n, "objects": len(groups), "reference_span": r_span})]
    return []
