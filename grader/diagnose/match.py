"""Which known mistakes a failing picture looks like.

A mutant is reported when the student's render is much closer to it than
to the reference: its mean error against the student is below
``CLOSER_RATIO`` times the reference's.  That keeps a diagnosis honest: a
picture that is wrong in some new way matches nothing and gets no label.
"""
from __future__ import annotations

import numpy as np

from ..compare.metrics import image_distance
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
    d_ref = image_distance(student, reference, mask)
    found = []
    for mid, image in mutants.items():
        d = image_distance(student, image, mask)
        if d_ref > 0.0 and d < CLOSER_RATIO * d_ref:
            found.append(Diagnosis(mid, messages[mid], distance=d, reference_distance=d_ref))
    found.sort(key=lambda x: x.distance)
    return found[:MAX_DIAGNOSES]
