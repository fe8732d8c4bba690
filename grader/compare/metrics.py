"""Comparing a student's render with the reference's: pure NumPy on arrays."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..model.lab import Tolerance
from .masks import CompareMasks


@dataclass
class Comparison:
    passed: bool
    verdict: str  # "pass", "lighting", "geometry", "nan-output", "too-few-pixels" (the lab's fault),
    # "undefined" (grading/lighting.py: colours GLSL leaves undefined, never judged)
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


def all_finite(image: np.ndarray, channels: slice = slice(None)) -> np.ndarray:
    """(..., C) -> (...) bool: every one of ``channels`` finite.

    numpy's ``all`` over a 3- or 4-long axis and logical ops on strided channel views
    are slow; for 1, 2, 4 or 8 channels a pixel's C flags are read instead as one
    unsigned integer and tested against the pattern of ``channels`` at once.
    """
    finite = np.isfinite(image)
    c = image.shape[-1]
    if c in (1, 2, 4, 8) and finite.flags.c_contiguous:
        pattern = np.zeros(c, dtype=bool)
        pattern[channels] = True
        as_int = np.dtype(f"u{c}")
        want = pattern.view(as_int)[0]
        return (finite.view(as_int)[..., 0] & want) == want
    finite = finite[..., channels]
    out = finite[..., 0].copy()
    for k in range(1, finite.shape[-1]):
        out &= finite[..., k]
    return out


def pixel_error(student: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """Largest absolute channel difference per pixel, (H, W); NaN where either is non-finite."""
    return channel_max(np.abs(student.astype(np.float64) - reference.astype(np.float64)))


def _pixels(image: np.ndarray, index: np.ndarray) -> np.ndarray:
    """The whole pixels at flat indices ``index`` (any shape) of an (H, W, C) image.

    Gathered as rows of C values: a boolean gather of a channel slice is several times slower.
    """
    return np.take(image.reshape(-1, image.shape[-1]), index, axis=0)


def _difference(a: np.ndarray, b: np.ndarray, channels: slice) -> np.ndarray:
    """pixel_error's arithmetic on gathered whole pixels: |a - b| in float64, the maximum
    over ``channels`` (``a`` may broadcast against ``b``: one pixel against its nine
    neighbours).  The subtraction and the absolute value work in place: each large
    temporary is memory that glibc may give back to the system and fault in again on the
    next call, which costs more than the arithmetic."""
    if a.shape[-1] != b.shape[-1]:  # an RGB image beside an RGBA one
        a, b, channels = a[..., channels], b[..., channels], slice(None)
    d = b.astype(np.float64)
    np.subtract(a, d, out=d)  # |a - b| == |b - a| exactly: negation is exact
    return channel_max(np.abs(d, out=d)[..., channels])


def rows_error(student: np.ndarray, reference: np.ndarray, rows: np.ndarray, channels: slice = RGB) -> np.ndarray:
    """pixel_error of ``channels`` at the flat pixel indices ``rows`` of two (H, W, C) images."""
    return _difference(_pixels(student, rows), _pixels(reference, rows), channels)


# The 3x3 neighbourhood, as (dy, dx) rows.
_DY = np.repeat(np.arange(-1, 2), 3)[:, None]
_DX = np.tile(np.arange(-1, 2), 3)[:, None]


@dataclass(frozen=True)
class Neighbourhoods:
    """The 3x3 neighbourhoods of the pixels of a mask, as flat pixel indices: computed once
    and read by both directions of the band's test.  Neighbours run along the first axis,
    so the search's minimum is taken over whole rows.

    At the image's border a neighbour outside is clamped onto the border pixel beside it,
    which is in the neighbourhood already: a minimum over the nine is unchanged by the
    repeat, so no separate "inside" mask is needed."""

    pixels: np.ndarray  # (n,) flat index of each pixel of the mask, row by row
    index: np.ndarray  # (9, n) flat index of each neighbour, clamped into the image

    @classmethod
    def of(cls, where: np.ndarray) -> "Neighbourhoods":
        h, w = where.shape
        ys, xs = np.nonzero(where)
        index = np.clip(ys + _DY, 0, h - 1) * w + np.clip(xs + _DX, 0, w - 1)
        return cls(ys * w + xs, index)


def band_error(student: np.ndarray, reference: np.ndarray, ref_valid: np.ndarray, where: np.ndarray,
               neighbourhoods: Neighbourhoods | None = None, channels: slice = slice(None)) -> np.ndarray:
    """For the pixels in ``where``, the smallest error (over ``channels``) of ``student``'s
    pixel against any valid pixel of ``reference``'s 3x3 neighbourhood: one direction of
    the 1-pixel position-deviation test of the edge band.  Returns a
    (len(where.nonzero()),) array.

    Only the band's pixels are visited (a few percent of the image), which is
    what keeps the comparison cheap next to the render; their nine neighbours are
    gathered in one step (``neighbourhoods``: those of ``where``, when already known).
    """
    nb = neighbourhoods if neighbourhoods is not None else Neighbourhoods.of(where)
    e = _difference(_pixels(student, nb.pixels), _pixels(reference, nb.index), channels)  # (9, n)
    return np.where(ref_valid.reshape(-1)[nb.index], e, np.inf).min(axis=0)


def two_way_band_error(student: np.ndarray, reference: np.ndarray, ref_valid: np.ndarray,
                       student_valid: np.ndarray, where: np.ndarray, channels: slice = slice(None)) -> np.ndarray:
    """The edge band's error in both directions, as dEQP's position-deviation test:
    each student pixel must be found in the reference's neighbourhood *and* each
    reference pixel in the student's.  One direction alone lets a one-pixel
    feature of the reference (a thin highlight, a lit sliver) vanish unnoticed,
    since the student's pixel there matches the reference's neighbour beside it.
    """
    nb = Neighbourhoods.of(where)
    forward = band_error(student, reference, ref_valid, where, nb, channels)
    backward = band_error(reference, student, student_valid, where, nb, channels)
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
        return _compare(student_colour, student_coverage, reference_colour, masks, tol, channels)


def _compare(student_full, student_coverage, reference_full, masks: CompareMasks, tol: Tolerance,
             channels: slice) -> Comparison:
    ref_cov = masks.coverage
    # Where the reference itself is not finite the equation is undefined (e.g. kc = kl = kq = 0):
    # don't-care, like the set computed from the decision variables.
    dont_care = masks.dont_care | (ref_cov & ~all_finite(reference_full, channels))
    # Judged before the student's picture: a scene whose reference shows too little to compare
    # (nothing in view, degenerate triangles, all-undefined lighting) cannot grade anyone.
    covered = int(np.count_nonzero(ref_cov))
    reference_pixels = int(np.count_nonzero(ref_cov & ~dont_care))
    if reference_pixels < tol.min_compared_pixels:
        return Comparison(False, "too-few-pixels", {"reference_pixels": reference_pixels,
                                                    "covered_pixels": covered,
                                                    "min_compared_pixels": tol.min_compared_pixels})

    coverage_diff = (ref_cov != student_coverage) & ~masks.silhouette
    coverage_mismatch = int(np.count_nonzero(coverage_diff)) / max(covered, 1)

    both = ref_cov & student_coverage
    # Over everything the student drew: the band's backward test reads student pixels
    # beyond the reference's coverage too.
    finite = all_finite(student_full, channels) | ~student_coverage
    # NaN where GLSL leaves the answer undefined is never held against a student.
    nonfinite = both & ~finite & ~dont_care
    n_nonfinite = int(np.count_nonzero(nonfinite))
    metrics: dict[str, float] = {
        "covered_pixels": covered,
        "coverage_mismatch": coverage_mismatch,
        "nonfinite_pixels": n_nonfinite,
        "nonfinite_dont_care_pixels": int(np.count_nonzero(both & ~finite & dont_care)),
    }
    if n_nonfinite:
        y, x = np.argwhere(nonfinite)[0]
        metrics["nonfinite_at"] = [int(x), int(y)]  # first such pixel, x right, y down from the top
    if coverage_mismatch > tol.coverage_fraction:
        metrics["severity"] = coverage_mismatch / tol.coverage_fraction
        return Comparison(False, "geometry", metrics, coverage_diff=coverage_diff)

    compare = both & ~dont_care
    err = np.zeros(ref_cov.shape)
    direct = np.flatnonzero(compare & ~masks.band)
    err.reshape(-1)[direct] = rows_error(student_full, reference_full, direct, channels)
    in_band = compare & masks.band
    if in_band.any():
        valid_ref = ref_cov & ~dont_care
        valid_student = student_coverage & finite & ~dont_care
        err[in_band] = two_way_band_error(student_full, reference_full, valid_ref, valid_student, in_band,
                                          channels)
    n = max(int(np.count_nonzero(compare)), 1)
    if n_nonfinite:
        err[nonfinite] = np.inf
        metrics.update(nonfinite_fraction=float(n_nonfinite) / n, severity=np.inf)
        return Comparison(False, "nan-output", metrics, error=err, bad=nonfinite, coverage_diff=coverage_diff)

    vals = err[compare]
    bad = compare & (err > tol.pixel)
    n_bad = int(np.count_nonzero(bad))
    metrics.update(
        compared_pixels=int(np.count_nonzero(compare)),
        dont_care_pixels=int(np.count_nonzero(both & dont_care)),
        max_error=float(vals.max()) if vals.size else 0.0,
        mean_error=float(vals.mean()) if vals.size else 0.0,
        bad_fraction=float(n_bad) / n,
        bad_pixels=n_bad,
    )
    severity = max(
        metrics["bad_fraction"] / tol.bad_fraction,
        metrics["mean_error"] / tol.mean,
        metrics["max_error"] / tol.max,
    )
    metrics["severity"] = severity
    passed = severity <= 1.0
    return Comparison(passed, "pass" if passed else "lighting", metrics, error=err, bad=bad, coverage_diff=coverage_diff)
