"""Which known mistake, if any, explains a failing picture.

A mutant (the reference with one catalogue mistake) is named only when its
render explains the student's: compared as if it were the reference, with
the check's own tolerance and masks, the student's image would pass
(``confidence="exact"``: "looks exactly like") or come within
``RESEMBLES_FACTOR`` of passing (``"resembles"``).  Being merely closer than
the reference is not enough: a black or half-finished picture is closer to
many mutants than to the reference and is explained by none of them.  A
picture that no mutant explains gets no name; the check's message then says
what is wrong and where.  Calibration: docs/thresholds.md, "Diagnosis".
"""
from __future__ import annotations

import numpy as np

from ..compare.masks import CompareMasks
from ..compare.metrics import RGB, channel_max, compare_images
from ..model.lab import Tolerance
from ..model.result import Diagnosis

# A mutant "resembles" the student's image when the comparison against it is at most
# this many times past the check's thresholds (severity <= RESEMBLES_FACTOR), and it
# explains the picture EXPLAINS_BETTER times better than the reference does (a picture
# that is nearly right is "close" to every mutant that changes little).  Calibration on
# the measured corpus: docs/thresholds.md, "Diagnosis".
RESEMBLES_FACTOR = 5.0
EXPLAINS_BETTER = 5.0
# Beside the best, a mutant is named too only when the two cannot be told apart on this
# picture (their severities within TIE of each other: in this scene they render alike).
TIE = 0.1
MAX_DIAGNOSES = 3


def confidence_of(severity: float) -> str | None:
    if severity <= 1.0:
        return "exact"
    if severity <= RESEMBLES_FACTOR:
        return "resembles"
    return None


def rank_mutants(
    student: np.ndarray,
    student_coverage: np.ndarray,
    reference: np.ndarray,
    mutants: dict[str, np.ndarray],
    messages: dict[str, str],
    masks: CompareMasks,
    tol: Tolerance,
    reference_severity: float,
) -> list[Diagnosis]:
    """Diagnoses for the mutants whose render explains ``student``, best first (RGB compared).

    ``reference_severity`` is the check's own comparison (student against reference).
    """
    compare_mask = masks.interior & student_coverage
    if not compare_mask.any():
        return []
    # A cheap screen first: the mean distance over the compared pixels, student's pixels
    # gathered once.  Only mutants nearer than the reference get the full comparison.
    index = np.flatnonzero(compare_mask)
    s = np.take(student[..., RGB].reshape(-1, 3), index, axis=0)

    def distance(image: np.ndarray) -> float:
        e = channel_max(np.abs(s - np.take(image[..., RGB].reshape(-1, 3), index, axis=0)))
        e[~np.isfinite(e)] = 1.0
        return float(e.mean())

    d_ref = distance(reference)
    found = []
    for mid, image in mutants.items():
        d = distance(image)
        if not d < d_ref:
            continue
        cmp = compare_images(student, student_coverage, image, masks, tol)
        if cmp.verdict not in ("pass", "lighting"):
            continue
        confidence = confidence_of(cmp.severity)
        if confidence and cmp.severity * EXPLAINS_BETTER <= reference_severity:
            found.append(Diagnosis(mid, messages[mid], distance=d, reference_distance=d_ref,
                                   confidence=confidence, severity=cmp.severity))
    found.sort(key=lambda x: x.severity)
    # Only the best, and those as good: beside a mutant that looks exactly like the picture,
    # one that merely resembles it (or matches it less well) is not an explanation.  Ties
    # are kept: in this scene they render the same (no light ambient, say), and each is true.
    if found:
        best = found[0]
        found = [d for d in found if d.confidence == best.confidence and d.severity <= best.severity + TIE]
    return found[:MAX_DIAGNOSES]
