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
# this many times past the check's thresholds (severity <= RESEMBLES_FACTOR).  Student
# rewrites of catalogue mistakes measure up to 2.2; the closest wrong mutant of any
# measured case 17 (docs/thresholds.md).
RESEMBLES_FACTOR = 5.0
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
) -> list[Diagnosis]:
    """Diagnoses for the mutants whose render explains ``student``, best first (RGB compared)."""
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
        if confidence:
            found.append(Diagnosis(mid, messages[mid], distance=d, reference_distance=d_ref,
                                   confidence=confidence, severity=cmp.severity))
    found.sort(key=lambda x: x.severity)
    # Only as sure as the best: beside a mutant that looks exactly like the picture, one
    # that merely resembles it is not an explanation.  Several exact ones are kept: in
    # this scene they render the same (no light ambient, say), and each is true.
    if found:
        found = [d for d in found if d.confidence == found[0].confidence]
    return found[:MAX_DIAGNOSES]
