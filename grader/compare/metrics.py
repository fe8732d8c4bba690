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
    """For the pixels in ``where``, the smallest error against any valid reference
    pixel of their 3x3 neighbourhood: the 1-pixel position-deviation test of the
    edge band.  Returns a (len(where.nonzero()),) array.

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


def compare_images(
    student_colour: np.ndarray,
    student_coverage: np.ndarray,
    reference_colour: np.ndarray,
    masks: CompareMasks,
    tol: Tolerance,
) -> Comparison:
    """Decide whether a student's render matches the reference within ``tol``.

    Geometry (coverage) is judged first and separately, so a wrong vertex
    transform is reported as geometry and not as bad lighting.
    """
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
    finite[both] = np.all(np.isfinite(student_colour[both]), axis=-1)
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
        err[in_band] = band_error(student_colour, reference_colour, valid_ref, in_band)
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
    )
    severity = max(
        metrics["bad_fraction"] / tol.bad_fraction,
        metrics["mean_error"] / tol.mean,
        metrics["max_error"] / tol.max,
    )
    metrics["severity"] = severity
    passed = severity <= 1.0
    return Comparison(passed, "pass" if passed else "lighting", metrics, error=err, bad=bad, coverage_diff=coverage_diff)
