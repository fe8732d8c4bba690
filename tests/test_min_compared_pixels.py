"""A comparison that has (almost) nothing to compare is the lab's fault, never a pass
(issue 9): nothing covered (object behind the camera, degenerate triangles), everything
don't-care (zero-length normals), a reference that is not finite (all-zero attenuation)."""
from __future__ import annotations

import numpy as np
import pytest

from grader.compare.masks import CompareMasks
from grader.compare.metrics import compare_images
from grader.model.lab import Tolerance

H = W = 64


def _masks(coverage, dont_care=None):
    return CompareMasks(coverage=coverage, band=np.zeros_like(coverage),
                        dont_care=np.zeros_like(coverage) if dont_care is None else dont_care, dont_care_reasons={})


def _square(side: int) -> np.ndarray:
    m = np.zeros((H, W), bool)
    m[:side, :side] = True
    return m


def _images(value=0.5):
    return np.full((H, W, 4), value, np.float32), np.full((H, W, 4), value, np.float32)


@pytest.mark.parametrize("case", ["nothing-covered", "all-dont-care", "reference-not-finite", "a-few-pixels"])
def test_too_few_pixels_fail_as_the_labs_fault(case):
    student, reference = _images()
    coverage, dont_care = _square(40), None
    if case == "nothing-covered":
        coverage = np.zeros((H, W), bool)
    elif case == "all-dont-care":
        dont_care = coverage.copy()
    elif case == "reference-not-finite":
        reference[...] = np.inf
    else:
        coverage = _square(22)  # 484 pixels, just under the minimum
    cmp = compare_images(student, coverage, reference, _masks(coverage, dont_care), Tolerance())
    assert not cmp.passed and cmp.verdict == "too-few-pixels"
    assert cmp.metrics["reference_pixels"] < Tolerance().min_compared_pixels


def test_the_check_comes_before_the_students_geometry():
    """A student who draws where the reference draws nothing is not blamed for geometry."""
    student, reference = _images()
    empty = np.zeros((H, W), bool)
    cmp = compare_images(student, _square(40), reference, _masks(empty), Tolerance())
    assert cmp.verdict == "too-few-pixels"


def test_enough_pixels_compare_as_usual():
    student, reference = _images()
    coverage = _square(23)  # 529 pixels
    cmp = compare_images(student, coverage, reference, _masks(coverage), Tolerance())
    assert cmp.passed and cmp.metrics["compared_pixels"] == 529
