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

The rule itself (``naming_limit``, ``named``) knows nothing of pictures: it
takes each candidate's severity, the student's output compared against the
candidate as if it were the reference, and the colour lab applies it to the
colour functions' sample values (grader/colour/diagnosis.py).
"""
from __future__ import annotations

from typing import Iterable

import numpy as np

from ..compare.masks import CompareMasks
from ..compare.metrics import RGB, channel_max, compare_images
from ..model.lab import Tolerance
from ..model.message import literal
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
# rank_mutants screens every mutant on one in SCREEN_STRIDE of the compared pixels first.
SCREEN_STRIDE = 16


def confidence_of(severity: float) -> str | None:
    if severity <= 1.0:
        return "exact"
    if severity <= RESEMBLES_FACTOR:
        return "resembles"
    return None


def naming_limit(reference_severity: float) -> float:
    """The largest severity (the student's output against a mutant's) at which the mutant
    explains it: within RESEMBLES_FACTOR of passing, and EXPLAINS_BETTER times better than
    the reference does (``reference_severity``, the check's own comparison)."""
    return min(RESEMBLES_FACTOR, reference_severity / EXPLAINS_BETTER)


def explanation(mutant_id: str, message: str, severity: float, distance: float | None = None,
                reference_distance: float | None = None) -> Diagnosis:
    """A candidate diagnosis, worded by how well the mutant reproduces the output (``severity``)."""
    return Diagnosis(mutant_id, literal(message), distance=distance, reference_distance=reference_distance,
                     confidence=confidence_of(severity), severity=severity)


def named(candidates: Iterable[Diagnosis], reference_severity: float) -> list[Diagnosis]:
    """The candidates (each with its ``severity``) that explain the output, best first.

    Only those within ``naming_limit``; of those only the best, and those as good: beside a
    mutant that looks exactly like the output, one that merely resembles it (or matches it
    less well) is not an explanation.  Ties are kept: in this scene they render the same (no
    light ambient, say), and each is true.
    """
    limit = naming_limit(reference_severity)
    found = sorted((d for d in candidates if d.severity <= limit), key=lambda d: d.severity)
    if found:
        best = found[0]
        found = [d for d in found if d.confidence == best.confidence and d.severity <= best.severity + TIE]
    return found[:MAX_DIAGNOSES]


def rank_mutants(
    student: np.ndarray,
    student_coverage: np.ndarray,
    reference: np.ndarray,
    mutants: dict[str, np.ndarray],
    messages: dict[str, str],
    masks: CompareMasks,
    tol: Tolerance,
    reference_severity: float,
    reference_distance: float | None = None,
) -> list[Diagnosis]:
    """Diagnoses for the mutants whose render explains ``student``, best first (RGB compared).

    ``reference_severity`` (and mean error, ``reference_distance``) are the check's own
    comparison, the student's image against the reference's.
    """
    compare_mask = masks.interior & student_coverage
    if not compare_mask.any():
        return []
    limit = naming_limit(reference_severity)
    # A cheap screen first, exact in what it skips: off the edge band the comparison is one
    # to one, so the errors there, over all compared pixels, bound the severity from below.
    # Only mutants whose bound is within the limit get the full comparison.
    direct = compare_mask & ~masks.band
    n = int(compare_mask.sum())
    index = np.flatnonzero(direct)
    # Gather from the (H*W, C) view and then drop alpha: reshaping the RGB slice would copy
    # the whole image for every mutant.
    channels = student.shape[-1]
    s = np.take(student.reshape(-1, channels), index, axis=0)[:, RGB]

    def errors(image: np.ndarray, at: np.ndarray, s: np.ndarray) -> np.ndarray:
        e = channel_max(np.abs(s - np.take(image.reshape(-1, channels), at, axis=0)[:, RGB]))
        e[~np.isfinite(e)] = 0.0  # where the mutant is undefined the comparison does not look
        return e

    def severity_bound(image: np.ndarray) -> float:
        if not len(index):
            return 0.0
        e = errors(image, index, s)
        return max(float(e.sum()) / n / tol.mean, float((e > tol.pixel).sum()) / n / tol.bad_fraction,
                   float(e.max()) / tol.max)

    # Most mutants are far from the picture (bounds of tens to hundreds): a sample of the
    # pixels shows it.  Its count of bad pixels and its largest error are, exactly, at most
    # the full screen's (the same float32 errors, fewer of them), so skipping on them skips
    # nothing the full screen would keep; the mean is left out, as a float sum of fewer
    # terms is not exactly smaller.
    sample, s_sample = index[::SCREEN_STRIDE], s[::SCREEN_STRIDE]

    def sample_bound(image: np.ndarray) -> float:
        if not len(sample):
            return 0.0
        e = errors(image, sample, s_sample)
        return max(float((e > tol.pixel).sum()) / n / tol.bad_fraction, float(e.max()) / tol.max)

    found = []
    for mid, image in mutants.items():
        if sample_bound(image) > limit or severity_bound(image) > limit:
            continue
        cmp = compare_images(student, student_coverage, image, masks, tol)
        if cmp.verdict not in ("pass", "lighting") or cmp.severity > limit:
            continue
        found.append(explanation(mid, messages[mid], cmp.severity, float(cmp.metrics["mean_error"]),
                                 reference_distance))
    return named(found, reference_severity)
