"""The grids and the expected values, without GL: what the colour lab grades against."""
from __future__ import annotations

import colorsys
import math
import warnings

import numpy as np
import pytest

from grader.colour import expected as E
from grader.colour import grid as G
from grader.colour.evaluate import SIGNATURES
from grader.colour.compare import compare_values, pair_errors
from grader.model.lab import Tolerance

with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    import colour

RGB = G.rgb_grid()


def _has(points, p, atol=0.0):
    return bool(np.any(np.all(np.abs(points - np.asarray(p, dtype=np.float32)) <= atol, axis=1)))


# -- the grids -----------------------------------------------------------------


@pytest.mark.parametrize("p", [(0, 0, 0), (1, 1, 1), (0.5, 0.5, 0.5), (1, 0, 0), (0, 1, 0), (0, 0, 1),
                               (0, 1, 1), (1, 0, 1), (1, 1, 0)])
def test_rgb_grid_has_the_memorable_colours(p):
    assert _has(RGB, p)


def test_rgb_grid_has_many_greys_and_starts_with_black():
    greys = RGB[(RGB[:, 0] == RGB[:, 1]) & (RGB[:, 1] == RGB[:, 2])]
    assert len(np.unique(greys[:, 0])) >= 33
    assert tuple(RGB[0]) == (0, 0, 0)


def test_rgb_grid_crosses_the_hue_wrap_around_at_red():
    hls = E.rgb_to_hls(RGB)
    chroma = RGB.max(axis=1) - RGB.min(axis=1)
    h = hls[chroma >= G.HUE_MIN_CHROMA, 0]
    assert np.sum((h > 359.0) & (h < 360.0)) >= 5  # just below 360 (negative raw hue)
    assert np.sum((h > 0.0) & (h < 1.0)) >= 5  # just above 0
    assert np.sum(h == 0.0) >= 5  # exactly red
    assert h.min() >= 0.0 and h.max() < 360.0


def test_rgb_grid_is_dense_exact_and_deterministic():
    assert RGB.dtype == np.float32 and len(RGB) > G.LATTICE**3
    k = np.arange(G.LATTICE) / (G.LATTICE - 1)
    assert all(_has(RGB, (a, b, c)) for a in k[::8] for b in k[::8] for c in k[::8])
    assert np.array_equal(RGB, G.rgb_grid.__wrapped__())
    assert RGB.min() >= 0.0 and RGB.max() <= 1.0


def test_hls_grid_feeds_hues_outside_one_turn():
    h = G.hls_grid()[:, 0]
    assert (h < 0).sum() > 1000 and (h > 360).sum() > 1000
    assert h.min() <= -720 and h.max() >= 1080
    assert _has(G.hls_grid(), (360.0, 0.5, 1.0)) and _has(G.hls_grid(), (-120.0, 0.5, 1.0))
    l, s = G.hls_grid()[:, 1], G.hls_grid()[:, 2]
    assert {0.0, 1.0} <= set(np.unique(l)) and {0.0, 1.0} <= set(np.unique(s))


def test_channel_grid_straddles_both_srgb_knees():
    c = G.channel_grid()[:, 0]
    for knee in (0.04045, 0.0031308):
        assert ((c < knee) & (c > knee - 1e-4)).any() and ((c > knee) & (c < knee + 1e-4)).any()


def test_xyz_grid_has_black_first_and_covers_the_srgb_gamut():
    xyz = G.xyz_grid()
    assert tuple(xyz[0]) == (0, 0, 0)
    white = E.linear_rgb_to_xyz([[1.0, 1.0, 1.0]])[0]
    assert np.all(xyz.max(axis=0) >= white)


def test_pictures_have_the_documented_shapes():
    assert G.picture_rgb().shape == (112, 256, 3)
    assert G.picture_channel().shape == (144, 256, 3)
    assert G.picture_hls().shape == (128, 256, 3)
    h = G.picture_hls()[..., 0]
    assert h.min() < 0 and h.max() > 360


# -- expected values against the libraries, point by point -------------------------

SAMPLE = RGB[::7]


def test_hls_is_colorsys_in_degrees():
    got = E.rgb_to_hls(SAMPLE)
    for p, g in zip(SAMPLE.astype(float), got):
        h, l, s = colorsys.rgb_to_hls(*p)
        assert g == pytest.approx([h * 360.0, l, s], abs=1e-12)


def test_hls_to_rgb_is_colorsys_for_any_hue():
    pts = G.hls_grid()[::11].astype(float)
    got = E.hls_to_rgb(pts)
    for p, g in zip(pts, got):
        assert g == pytest.approx(colorsys.hls_to_rgb(p[0] / 360.0, p[1], p[2]), abs=1e-12)
    # any hue wraps: a turn more or less is the same colour
    base = pts[(pts[:, 0] >= 0) & (pts[:, 0] < 360)]
    for k in (-2, -1, 1, 2):
        shifted = base.copy()
        shifted[:, 0] += 360.0 * k
        assert np.allclose(E.hls_to_rgb(shifted), E.hls_to_rgb(base), atol=1e-9)


def test_hls_round_trip_on_the_grid():
    back = E.hls_to_rgb(E.rgb_to_hls(RGB))
    assert np.allclose(back, RGB, atol=1e-9)


def test_luminance_is_the_lectures_rec601_luma():
    y = E.luminance(RGB)[:, 0]
    assert np.allclose(y, RGB.astype(float) @ np.array([0.299, 0.587, 0.114]), atol=1e-12)
    assert E.luminance([[1, 1, 1]])[0, 0] == pytest.approx(1.0)


def test_cmy_and_cmyk_are_colour_science():
    assert np.allclose(E.rgb_to_cmy(RGB), 1.0 - RGB.astype(float), atol=0)
    sample = RGB[::37]
    got = E.rgb_to_cmyk(sample)
    for p, g in zip(sample.astype(float), got):
        with np.errstate(invalid="ignore", divide="ignore"):
            ref = colour.CMY_to_CMYK(colour.RGB_to_CMY(p))
        assert g == pytest.approx(ref, abs=1e-12)
    assert E.rgb_to_cmyk([[0, 0, 0]])[0] == pytest.approx([0, 0, 0, 1])
    assert np.all(np.isfinite(E.rgb_to_cmyk(RGB)))


def test_srgb_curves_are_colour_science_cctfs():
    c = G.channel_grid()
    assert np.allclose(E.srgb_to_linear(c), colour.cctf_decoding(c.astype(float), function="sRGB"), atol=1e-12)
    assert np.allclose(E.linear_to_srgb(c), colour.cctf_encoding(c.astype(float), function="sRGB"), atol=1e-12)
    assert np.allclose(E.linear_to_srgb(E.srgb_to_linear(c)), c, atol=1e-9)
    # the piecewise curve, not a 2.2 gamma
    assert E.srgb_to_linear([[0.04, 0.5, 1.0]])[0] == pytest.approx([0.04 / 12.92, 0.21404114, 1.0], abs=1e-7)


def test_xyz_is_srgb_d65_with_white_y_one():
    xyz = E.linear_rgb_to_xyz(RGB)
    ref = colour.sRGB_to_XYZ(RGB.astype(float), apply_cctf_decoding=False)
    assert np.allclose(xyz, ref, atol=1e-6)  # the two colour-science routes agree
    white = E.linear_rgb_to_xyz([[1, 1, 1]])[0]
    assert white[1] == pytest.approx(1.0, abs=1e-12)
    assert colour.XYZ_to_xy(white) == pytest.approx(E.d65_xy(), abs=1e-4)


def test_xyY_is_colour_science_and_black_is_the_d65_white_point():
    xyz = G.xyz_grid()
    got = E.xyz_to_xyY(xyz)
    nonblack = xyz.sum(axis=1) > 0
    assert np.allclose(got[nonblack], colour.XYZ_to_xyY(xyz[nonblack].astype(float)), atol=1e-12)
    assert got[0] == pytest.approx([0.3127, 0.3290, 0.0], abs=1e-12)


def test_every_function_has_expected_values_and_channels():
    for fn, sig in SIGNATURES.items():
        x = G.grid_for(fn)
        e = E.expected(fn, x)
        assert e.shape == (len(x), sig.components) == (len(x), len(E.CHANNELS[fn]))
        assert np.all(np.isfinite(e))


def test_lecture_hls_bytes():
    """The README's note: the lecture's hue bytes against exact degrees."""
    byte = lambda rgb: E.rgb_to_hls([rgb])[0, 0] * 255.0 / 360.0  # noqa: E731
    assert byte((0, 1, 1)) == pytest.approx(127.5)  # the lecture's cyan: 127
    assert byte((1, 1, 0)) == pytest.approx(42.5)  # yellow: 42
    assert byte((1, 0, 1)) == pytest.approx(212.5)  # magenta: 213
    assert 170 * 360.0 / 255.0 == pytest.approx(240.0)  # the lecture's grey hue
    assert E.rgb_to_hls([(0.5, 0.5, 0.5)])[0, 0] == 0.0  # colorsys: 0 (not graded)


# -- what is graded and how errors count ------------------------------------------


def test_hue_is_not_graded_on_or_near_the_grey_axis():
    g = E.graded("rgb_to_hls", RGB)
    chroma = RGB.max(axis=1) - RGB.min(axis=1)
    assert not g[chroma == 0, 0].any() and g[chroma == 0, 2].all()  # greys: S must be 0
    near = (chroma > 0) & (chroma < G.HUE_MIN_CHROMA)
    assert near.sum() >= 12 and not g[near, 0].any() and not g[near, 2].any() and g[:, 1].all()
    assert g[chroma >= G.HUE_MIN_CHROMA].all()


def test_hue_errors_are_circular_but_must_be_in_range():
    graded = np.ones((4, 3), dtype=bool)
    ref = np.array([[0.0, 0.5, 1], [359.999, 0.5, 1], [330.0, 0.5, 1], [10.0, 0.5, 1]])
    out = np.array([[359.9999, 0.5, 1], [0.0005, 0.5, 1], [-30.0, 0.5, 1], [370.0, 0.5, 1]])
    e = pair_errors("rgb_to_hls", out, ref, graded)
    assert e[0] == pytest.approx(1e-4 / 360, rel=1e-3)
    assert e[1] == pytest.approx(1.5e-3 / 360, rel=1e-3)
    assert e[2] == pytest.approx(30.0 / 360)  # -30 is 330 on the circle, but out of range
    assert e[3] == pytest.approx(10.0 / 360)


def test_nonfinite_outputs_fail_with_their_input():
    x = np.array([[0, 0, 0], [0.5, 0.5, 0.5]], dtype=np.float32)
    out = np.array([[np.nan, np.nan, np.nan, 1.0], [0, 0, 0, 0.5]], dtype=np.float32)
    exp = E.rgb_to_cmyk(x)
    cmp = compare_values("rgb_to_cmyk", x, out, exp, E.graded("rgb_to_cmyk", x), Tolerance(1e-4, 1e-3, 1e-5, 1e-3))
    assert not cmp.passed and cmp.verdict == "nan-output" and cmp.metrics["worst_input"] == [0, 0, 0]
    assert math.isinf(cmp.severity)
    # both sides non-finite at the same place: equal (how a mutant is matched)
    assert pair_errors("rgb_to_cmyk", out, out, np.ones((2, 4), bool)).max() == 0.0


def test_cmyk_is_not_graded_where_one_minus_k_cancels():
    x = np.array([[2.0**-12, 0, 0], [0, 0, 0], [2.0**-10, 0, 0]], dtype=np.float32)
    g = E.graded("rgb_to_cmyk", x)
    assert g.tolist() == [[False, False, False, True], [True] * 4, [True] * 4]
