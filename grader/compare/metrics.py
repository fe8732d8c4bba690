"""Comparing a student's render with the reference's: pure NumPy on arrays."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..model.lab import Tolerance
from .masks import CompareMasks


@dataclass
class Comparison:
    passed: bool
    verdict: str  # "pass", "lighting", "geometry", "nan-output", "too-few-pixels" (the lab's fault)
    metrics: dict[str, float] = field(default_factory=dict)
    error: np.ndarray | None = None  # (H, W) per-pixel error used for the decision (0 outside the mask)
    bad: np.ndarray | None = None  # (H, W) bool, pixels over the per-pixel threshold
    coverage_diff: np.ndarray | None = None  # (H, W) bool, coverage mismatches outside the band

    @property
    def severity(self) -> float:
        """How far past its thresholds the comparison is (1.0 = just failing)."""
        return float(self.metrics.get("severity", 0.0))


RGB = slice(0, 3)
ALPHA = slice(3, 4)


def channel_max(a: np.ndarray) -> np.ndarray:
    """max over the last (channel) axis, column by column: numpy's reduction over a
    length-4 axis is several times slower.  NaN propagates, as with np.max."""
    out = a[..., 0]
    for c in range(1, a.shape[-1]):
        out = np.maximum(out, a[..., c])
    return out


def pixel_error(student: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """Largest absolute channel difference per pixel, (H, W); NaN where either is non-finite."""
    return channel_max(np.abs(student.astype(np.float64) - reference.astype(np.float64)))


def band_error(student: np.ndarray, reference: np.ndarray, ref_valid: np.ndarray, where: np.ndarray) -> np.ndarray:
    """For the pixels in ``where``, the smallest error of ``student``'s pixel against any
    valid pixel of ``reference``'s 3x3 neighbourhood: one direction of the 1-pixel
    position-deviation test of the edge band.  Returns a (len(where.nonzero()),) array.

    Only the band's pixels are visited (a few percent of the image), which is
    what keeps the comparison cheap next to the render.
    """
    h, w = ref_valid.shape
    ys, xs = np.nonzero(where)
    s = student[ys, xs].astype(np.float64)
    best = np.full(len(ys), np.inf)
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            yy, xx = ys + dy, xs + dx
            inside = (yy >= 0) & (yy < h) & (xx >= 0) & (xx < w)
            yy, xx = np.clip(yy, 0, h - 1), np.clip(xx, 0, w - 1)
            e = channel_max(np.abs(s - reference[yy, xx].astype(np.float64)))
            best = np.minimum(best, np.where(inside & ref_valid[yy, xx], e, np.inf))
    return best


def two_way_band_error(student: np.ndarray, reference: np.ndarray, ref_valid: np.ndarray,
                       student_valid: np.ndarray, where: np.ndarray) -> np.ndarray:
    """The edge band's error in both directions, as dEQP's position-deviation test:
    each student pixel must be found in the reference's neighbourhood *and* each
    reference pixel in the student's.  One direction alone lets a one-pixel
    feature of the reference (a thin highlight, a lit sliver) vanish unnoticed,
    since the student's pixel there matches the reference's neighbour beside it.
    """
    forward = band_error(student, reference, ref_valid, where)
    backward = band_error(reference, student, student_valid, where)
    return np.maximum(forward, backward)


def compare_images(
    student_colour: np.ndarray,
    student_coverage: np.ndarray,
    reference_colour: np.ndarray,
    masks: CompareMasks,
    tol: Tolerance,
    channels: slice = RGB,
) -> Comparison:
    """Decide whether a student's render matches the reference within ``tol``.

    Geometry (coverage) is judged first and separately, so a wrong vertex
    transform is reported as geometry and not as bad lighting.  Only
    ``channels`` are compared: R, G, B by default, since the output alpha is
    judged once per submission on its own (``compare_alpha``) rather than
    failing every term check it appears in.
    """
    # A student's undefined output (an unwritten `out`) holds arbitrary bits, signalling NaNs
    # among them: they are judged below as non-finite, not warned about while converted.
    with np.errstate(invalid="ignore", over="ignore"):
        return _compare(student_colour[..., channels], student_coverage, reference_colour[..., channels], masks, tol)


def _compare(student_colour, student_coverage, reference_colour, masks: CompareMasks, tol: Tolerance) -> Comparison:
    ref_cov = masks.coverage
    # Where the reference itself is not finite the equation is undefined (e.g. kc = kl = kq = 0):
    # don't-care, like the set computed from the decision variables.
    dont_care = masks.dont_care.copy()
    dont_care[ref_cov] |= ~np.all(np.isfinite(reference_colour[ref_cov]), axis=-1)
    # Judged before the student's picture: a scene whose reference shows too little to compare
    # (nothing in view, degenerate triangles, all-undefined lighting) cannot grade anyone.
    reference_pixels = int((ref_cov & ~dont_care).sum())
    if reference_pixels < tol.min_compared_pixels:
        return Comparison(False, "too-few-pixels", {"reference_pixels": reference_pixels,
                                                    "covered_pixels": int(ref_cov.sum()),
                                                    "min_compared_pixels": tol.min_compared_pixels})

    coverage_diff = (ref_cov != student_coverage) & ~masks.silhouette
    n_ref = max(int(ref_cov.sum()), 1)
    coverage_mismatch = float(coverage_diff.sum()) / n_ref

    both = ref_cov & student_coverage
    finite = np.ones(ref_cov.shape, dtype=bool)
    # Over everything the student drew: the band's backward test reads student pixels
    # beyond the reference's coverage too.
    finite[student_coverage] = np.all(np.isfinite(student_colour[student_coverage]), axis=-1)
    # NaN where GLSL leaves the answer undefined is never held against a student.
    nonfinite = both & ~finite & ~dont_care
    metrics: dict[str, float] = {
        "covered_pixels": int(ref_cov.sum()),
        "coverage_mismatch": coverage_mismatch,
        "nonfinite_pixels": int(nonfinite.sum()),
        "nonfinite_dont_care_pixels": int((both & ~finite & dont_care).sum()),
    }
    if nonfinite.any():
        y, x = np.argwhere(nonfinite)[0]
        metrics["nonfinite_at"] = [int(x), int(y)]  # first such pixel, x right, y down from the top
    if coverage_mismatch > tol.coverage_fraction:
        metrics["severity"] = coverage_mismatch / tol.coverage_fraction
        return Comparison(False, "geometry", metrics, coverage_diff=coverage_diff)

    compare = both & ~dont_care
    err = np.zeros(ref_cov.shape)
    direct = compare & ~masks.band
    err[direct] = pixel_error(student_colour[direct], reference_colour[direct])
    in_band = compare & masks.band
    if in_band.any():
        valid_ref = ref_cov & ~dont_care
        valid_student = student_coverage & finite & ~dont_care
        err[in_band] = two_way_band_error(student_colour, reference_colour, valid_ref, valid_student, in_band)
    err[nonfinite] = np.inf
    n = max(int(compare.sum()), 1)
    if nonfinite.any():
        metrics.update(nonfinite_fraction=float(nonfinite.sum()) / n, severity=np.inf)
        return Comparison(False, "nan-output", metrics, error=err, bad=nonfinite, coverage_diff=coverage_diff)

    vals = err[compare]
    bad = compare & (err > tol.pixel)
    metrics.update(
        compared_pixels=int(compare.sum()),
        dont_care_pixels=int((both & dont_care).sum()),
        max_error=float(vals.max()) if vals.size else 0.0,
        mean_error=float(vals.mean()) if vals.size else 0.0,
        bad_fraction=float(bad.sum()) / n,
        bad_pixels=int(bad.sum()),
    )
    severity = max(
        metrics["bad_fraction"] / tol.bad_fraction,
        metrics["mean_error"] / tol.mean,
        metrics["max_error"] / tol.max,
    )
    metrics["severity"] = severity
    passed = severity <= 1.0
    return Comparison(passed, "pass" if passed else "lighting", metrics, error=err, bad=bad, coverage_diff=coverage_diff)
