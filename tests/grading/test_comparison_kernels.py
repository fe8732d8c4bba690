"""The comparison's fast kernels against their definitions, written out the slow way.

compare_images, the diagnosis screen and the pictures gather pixels by flat index,
test finiteness a pixel at a time and search the edge band's neighbourhoods in one
step; each must give exactly what its plain definition gives, NaN and Inf included.
"""
from __future__ import annotations

import numpy as np
import pytest

from grader.compare.masks import CompareMasks
from grader.compare.metrics import ALPHA, RGB, all_finite, band_error, compare_images, pixel_error, rows_error
from grader.io.images import heatmap, read_image, write_image
from grader.model.lab import Tolerance


def _image(rng, h, w, c, specials=True):
    img = rng.random((h, w, c)).astype(np.float32)
    if specials:
        for value in (np.nan, np.inf, -np.inf):
            img[rng.random((h, w, c)) < 0.03] = value
    return img


@pytest.mark.parametrize("c", [1, 2, 3, 4, 5, 8])
def test_all_finite_is_every_channel_finite(c):
    rng = np.random.default_rng(c)
    img = _image(rng, 7, 11, c)
    for channels in (slice(None), slice(0, min(3, c)), slice(c - 1, c), slice(1, c)):
        if not len(range(c)[channels]):
            continue
        want = np.isfinite(img[..., channels]).all(axis=-1)
        assert np.array_equal(all_finite(img, channels), want)
    # a channel view (not contiguous) as well
    assert np.array_equal(all_finite(img[..., :1]), np.isfinite(img[..., 0]))


def _band_error_by_definition(student, reference, ref_valid, where):
    h, w = ref_valid.shape
    out = []
    for y, x in zip(*np.nonzero(where)):
        best = np.inf
        for dy in (-1, 0, 1):
            for dx in (-1, 0, 1):
                yy, xx = y + dy, x + dx
                if 0 <= yy < h and 0 <= xx < w and ref_valid[yy, xx]:
                    e = np.max(np.abs(student[y, x].astype(np.float64) - reference[yy, xx].astype(np.float64)))
                    best = np.minimum(best, e)  # NaN propagates, as the search's minimum does
        out.append(best)
    return np.array(out, dtype=np.float64)


def test_band_error_is_the_neighbourhood_search_by_definition():
    rng = np.random.default_rng(5)
    student, reference = _image(rng, 9, 12, 4), _image(rng, 9, 12, 4, specials=False)
    ref_valid = rng.random((9, 12)) < 0.7
    where = rng.random((9, 12)) < 0.5
    where[0, :] = where[-1, :] = where[:, 0] = where[:, -1] = True  # the image's borders
    with np.errstate(invalid="ignore"):
        got = band_error(student[..., RGB], reference[..., RGB], ref_valid, where)
        want = _band_error_by_definition(student[..., :3], reference[..., :3], ref_valid, where)
        assert np.array_equal(got, want, equal_nan=True)
        # whole pixels with a channel slice give the same as the slice's view
        full = band_error(student, reference, ref_valid, where, channels=RGB)
    assert np.array_equal(full, got, equal_nan=True)


def test_rows_error_is_pixel_error_of_the_gathered_pixels():
    rng = np.random.default_rng(9)
    a, b = _image(rng, 8, 10, 4), _image(rng, 8, 10, 4)
    pick = rng.random((8, 10)) < 0.6
    with np.errstate(invalid="ignore"):
        for channels in (RGB, ALPHA):
            want = pixel_error(a[..., channels][pick], b[..., channels][pick])
            got = rows_error(a, b, np.flatnonzero(pick), channels)
            assert np.array_equal(got, want, equal_nan=True)


def test_compare_images_error_map_is_the_per_pixel_definition():
    """Off the band, the error is the pixel's own; on it, the two-way search's; NaN pixels fail."""
    rng = np.random.default_rng(11)
    h, w = 12, 14
    coverage = np.ones((h, w), bool)
    band = np.zeros((h, w), bool)
    band[:, 6:8] = True
    masks = CompareMasks(coverage, band, np.zeros((h, w), bool), {})
    ref = rng.random((h, w, 4)).astype(np.float32)
    student = (ref + rng.normal(0.0, 0.01, ref.shape)).astype(np.float32)
    tol = Tolerance(min_compared_pixels=0)
    cmp = compare_images(student, coverage, ref, masks, tol)
    direct = ~band
    assert np.array_equal(cmp.error[direct], pixel_error(student[..., :3][direct], ref[..., :3][direct]))
    forward = _band_error_by_definition(student[..., :3], ref[..., :3], coverage, band)
    backward = _band_error_by_definition(ref[..., :3], student[..., :3], coverage, band)
    assert np.array_equal(cmp.error[band], np.maximum(forward, backward))
    assert cmp.metrics["bad_pixels"] == int((cmp.error > tol.pixel).sum())
    # an RGB-only reference compares the same as its RGBA render
    rgb_only = compare_images(student, coverage, np.ascontiguousarray(ref[..., :3]), masks, tol)
    assert rgb_only.metrics == cmp.metrics and np.array_equal(rgb_only.error, cmp.error)
    student[3, 7, 1] = np.nan
    nan = compare_images(student, coverage, ref, masks, tol)
    assert nan.verdict == "nan-output" and nan.metrics["nonfinite_at"] == [7, 3]


def test_the_heatmap_of_the_compared_pixels_is_the_whole_maps_there_and_grey_elsewhere():
    rng = np.random.default_rng(2)
    error = rng.random((20, 30)) * 0.15
    error[rng.random(error.shape) < 0.05] = np.nan
    error[rng.random(error.shape) < 0.05] = np.inf
    mask = rng.random(error.shape) < 0.4
    whole = heatmap(error, 0.1)
    masked = heatmap(error, 0.1, mask=mask)
    assert np.array_equal(masked[mask], whole[mask])
    assert (masked[~mask] == np.float32(0.25)).all()
    assert (heatmap(error, 0.1, mask=np.zeros(error.shape, bool)) == np.float32(0.25)).all()


def test_png_clamps_nan_and_infinities_as_displayed(tmp_path):
    img = np.array([[[np.nan, np.inf, -np.inf], [-0.5, 1.5, 0.5]]], dtype=np.float32)
    back = read_image(write_image(tmp_path / "x.png", img))
    assert np.array_equal(np.round(back * 255).astype(int), [[[0, 255, 0], [0, 255, 128]]])


def test_the_sampled_screen_names_what_the_full_screen_names(monkeypatch):
    """rank_mutants screens on one pixel in SCREEN_STRIDE first: mutants that differ only off the
    sample, or only a little, or a lot, get the same diagnoses as with every pixel screened."""
    from grader.diagnose import match

    rng = np.random.default_rng(4)
    h, w = 24, 24
    coverage = np.ones((h, w), bool)
    band = np.zeros((h, w), bool)
    band[:, 11:13] = True
    masks = CompareMasks(coverage, band, np.zeros((h, w), bool), {})
    tol = Tolerance(min_compared_pixels=0)
    reference = np.full((h, w, 4), 0.5, np.float32)
    student = reference.copy()
    student[..., :3] = 0.3
    mutants, messages = {}, {}
    for k in range(12):
        m = student.copy()
        m[..., :3] += rng.normal(0.0, 0.004 * k, (h, w, 3)).astype(np.float32)
        if k % 3 == 0:  # off the sample: every pixel but those the stride visits
            off = np.ones(h * w, bool)
            off[np.flatnonzero(~band)[::match.SCREEN_STRIDE]] = False
            m.reshape(-1, 4)[off.reshape(-1) & ~band.reshape(-1), :3] += 0.2
        mutants[f"m{k}"], messages[f"m{k}"] = m, f"mistake {k}"
    severity = compare_images(student, coverage, reference, masks, tol).severity
    found = match.rank_mutants(student, coverage, reference, mutants, messages, masks, tol, severity)
    monkeypatch.setattr(match, "SCREEN_STRIDE", 1)
    assert match.rank_mutants(student, coverage, reference, mutants, messages, masks, tol, severity) == found
    assert found and found[0].id == "m1"  # the one within tolerance, not m0 (far off the sample)
