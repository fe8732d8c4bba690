"""Which known mistakes a failing picture looks like.

A mutant is reported when the student's render is much closer to it than
to the reference: its mean error against the student is below
``CLOSER_RATIO`` times the reference's.  That keeps a diagnosis honest: a
picture that is wrong in some new way matches nothing and gets no label.
"""
from __future__ import annotations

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
    found = []
    for mid, image in mutants.items():
        d = distance(image)
        if d_ref > 0.0 and d < CLOSER_RATIO * d_ref:
            found.append(Diagnosis(mid, messages[mid], distance=d, reference_distance=d_ref))
    found.sort(key=lambda x: x.distance)
    return found[:MAX_DIAGNOSES]
