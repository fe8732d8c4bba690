"""Which known mistakes a failing picture looks like.

A mutant is reported when the student's render is much closer to it than
to the reference: its mean error against the student is below
``CLOSER_RATIO`` times the reference's.  That keeps a diagnosis honest: a
picture that is wrong in some new way matches nothing and gets no label.
"""
from __future__ import annotations

from typing import Mapping, Optional

import numpy as np

from ..compare.metrics import channel_max
from ..model.result import Diagnosis

CLOSER_RATIO = 0.25
MAX_DIAGNOSES = 3


def rank_mutants(
    student: np.ndarray,
    reference: np.ndarray,
    mutants: dict[str, np.ndarray],
    messages: dict[str, str],
    mask: np.ndarray,
) -> list[Diagnosis]:
    """Diagnoses for the mutants much closer to ``student`` than ``reference`` is, best first."""
    if not mask.any():
        return []
    # The student's compared pixels are gathered once; each mutant costs one gather and
    # one float32 reduction (float32 is ample for distances compared by a ratio of 4).
    index = np.flatnonzero(mask)
    channels = student.shape[-1]
    s = np.take(student.reshape(-1, channels), index, axis=0)

    def distance(image: np.ndarray) -> float:
        e = channel_max(np.abs(s - np.take(image.reshape(-1, channels), index, axis=0)))
        e[~np.isfinite(e)] = 1.0
        return float(e.mean())

    d_ref = distance(reference)
    return rank_distances({mid: distance(image) for mid, image in mutants.items()}, d_ref, messages)


def rank_distances(distances: Mapping[str, float], reference_distance: float, messages: Mapping[str, str], *,
                   near_best: Optional[float] = None) -> list[Diagnosis]:
    """The ranking rule every kind of lab uses, on distances measured its own way.

    ``distances`` maps each candidate mistake to its distance from the student's
    output and ``reference_distance`` is the reference's; a mistake is named when
    it is CLOSER_RATIO times closer than the reference, best first, at most
    MAX_DIAGNOSES.  ``near_best`` also drops those more than that factor farther
    than the best one (the colour lab: several mistakes of one kind, a hue in turns
    or in radians, can all beat the reference; only the one that explains the
    output is named).
    """
    if not reference_distance > 0.0:
        return []
    found = sorted((Diagnosis(mid, messages[mid], distance=d, reference_distance=reference_distance)
                    for mid, d in distances.items() if d < CLOSER_RATIO * reference_distance),
                   key=lambda x: x.distance)
    if near_best is not None and found:
        found = [x for x in found if x.distance <= near_best * found[0].distance]
    return found[:MAX_DIAGNOSES]
