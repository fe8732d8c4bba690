"""The inputs the colour functions are evaluated on: pure NumPy, deterministic.

Every grid is an (N, 3) float32 array: the values the student's shader reads
from its input texture, and (cast to float64) exactly the values the library
references are computed from, so the comparison measures the student's
arithmetic and not a rounding of the inputs.

Grids start with their *special points* (black, white, the greys, the
primaries and secondaries, the hue wrap-around at red, ...), so that the first
failing point reported to a student is a memorable colour whenever possible.
Then comes a lattice with dyadic steps (exact in float32), then seeded random
points.  ``picture_*`` are small images of the same domains for the report.
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np

LATTICE = 33  # RGB lattice k/32, k = 0..32 (exact binary fractions)
RANDOM_POINTS = 4096
SEED = 0x601  # fixed: grids are the same on every run and machine

# Hue and saturation are not graded closer than this to the grey axis
# (max - min < HUE_MIN_CHROMA); see docs/colour-lab.md for the derivation.
HUE_MIN_CHROMA = 2.0**-10

# Which domain each lab function reads.
FUNCTION_DOMAIN = {
    "luminance": "rgb",
    "rgb_to_cmy": "rgb",
    "rgb_to_cmyk": "rgb",
    "rgb_to_hls": "rgb",
    "hls_to_rgb": "hls",
    "srgb_to_linear": "channel",
    "linear_to_srgb": "channel",
    "linear_rgb_to_xyz": "rgb",
    "xyz_to_xyY": "xyz",
}


def _f32(points) -> np.ndarray:
    return np.ascontiguousarray(np.asarray(points, dtype=np.float64).reshape(-1, 3), dtype=np.float32)


def _lattice(values) -> np.ndarray:
    v = np.asarray(values, dtype=np.float64)
    a, b, c = np.meshgrid(v, v, v, indexing="ij")
    return np.stack([a.ravel(), b.ravel(), c.ravel()], axis=-1)


def rgb_special() -> np.ndarray:
    """Black, white, greys, primaries, secondaries, the red hue wrap-around, near-greys."""
    pts = [
        (0, 0, 0), (1, 1, 1),
        (1, 0, 0), (0, 1, 0), (0, 0, 1),  # primaries
        (0, 1, 1), (1, 0, 1), (1, 1, 0),  # secondaries: cyan 180, magenta 300, yellow 60 degrees
        (0.5, 0, 0), (0, 0.5, 0), (0, 0, 0.5), (1, 0.5, 0.5), (0.5, 1, 0.5), (0.5, 0.5, 1),
        (0, 0.5, 0.5), (0.5, 0, 0.5), (0.5, 0.5, 0),
    ]
    greys = [(g, g, g) for g in np.linspace(0.0, 1.0, 65)]
    # Around red, where the hue wraps from 360 back to 0: blue a hair above green
    # gives a hue just below 360 (a negative raw hue that must be wrapped).
    wrap = []
    for e in (2.0**-9, 2.0**-7, 2.0**-5, 0.1, 0.25):
        for r, lo in ((1.0, 0.0), (0.75, 0.25), (0.5, 0.0), (1.0, 0.5), (0.25, 0.0)):
            wrap += [(r, lo, lo + e * (r - lo)), (r, lo + e * (r - lo), lo)]
        wrap += [(1.0, e, e), (0.5, 0.5 * e, 0.5 * e)]  # hue exactly 0
    # Near the grey axis (only L is graded there, see HUE_MIN_CHROMA).
    near = []
    for g in (0.125, 0.5, 0.875):
        for d in (2.0**-16, 2.0**-12):
            near += [(g + d, g, g), (g, g + d, g), (g, g, g + d), (g + d, g, g - d)]
    return np.asarray(pts + greys + wrap + near, dtype=np.float64)


def _random_unit(n: int, seed: int) -> np.ndarray:
    return np.random.default_rng(seed).random((n, 3))


@lru_cache(maxsize=None)
def rgb_grid() -> np.ndarray:
    """Special points, the 33^3 lattice of the RGB cube and seeded random colours."""
    lattice = _lattice(np.arange(LATTICE) / (LATTICE - 1))
    grid = _f32(np.concatenate([rgb_special(), lattice, _random_unit(RANDOM_POINTS, SEED)]))
    grid.setflags(write=False)
    return grid


@lru_cache(maxsize=None)
def channel_grid() -> np.ndarray:
    """For the per-channel sRGB curves: the RGB grid, a fine grey ramp and both curve knees."""
    ramp = np.linspace(0.0, 1.0, 4097)
    knees = []
    for k in (0.04045, 0.0031308):
        knees += list(k + np.linspace(-2e-4, 2e-4, 41))
    knees = np.asarray(knees)[:, None].repeat(3, axis=1)
    # Different channels at different places of the curve in one colour.
    mixed = np.stack([ramp, ramp[::-1], np.roll(ramp, 1000)], axis=-1)
    grid = _f32(np.concatenate([ramp[:, None].repeat(3, axis=1), knees, mixed, rgb_grid()]))
    grid.setflags(write=False)
    return grid


@lru_cache(maxsize=None)
def hls_grid() -> np.ndarray:
    """(H degrees, L, S): H from -720 to 1080 (two turns either side), L and S over [0, 1]."""
    hues = np.arange(-720.0, 1080.0 + 1e-9, 7.5)
    ls = np.arange(17) / 16.0
    ss = np.arange(9) / 8.0
    h, l, s = np.meshgrid(hues, ls, ss, indexing="ij")
    lattice = np.stack([h.ravel(), l.ravel(), s.ravel()], axis=-1)
    special_h = np.array([0.0, 60.0, 120.0, 180.0, 240.0, 300.0, 360.0, -360.0, 720.0,
                          -1e-3, 1e-3, 359.999, 360.001, -0.5, 0.5, 359.5, 360.5, -120.0, 480.0])
    special = np.array([(h, l, s) for h in special_h for l in (0.0, 0.25, 0.5, 0.75, 1.0) for s in (0.0, 0.5, 1.0)])
    rnd = _random_unit(RANDOM_POINTS, SEED + 1)
    rnd[:, 0] = rnd[:, 0] * 2160.0 - 1080.0  # any real hue, three turns either side
    grid = _f32(np.concatenate([special, lattice, rnd]))
    grid.setflags(write=False)
    return grid


@lru_cache(maxsize=None)
def xyz_grid() -> np.ndarray:
    """CIE XYZ: black first, a lattice over [0, 1.125]^3 (beyond the sRGB gamut) and random points."""
    lattice = _lattice(np.arange(19) / 16.0)
    rnd = _random_unit(RANDOM_POINTS, SEED + 2) * np.array([0.96, 1.0, 1.09])
    special = np.array([(0, 0, 0), (0.9505, 1.0, 1.089), (1, 1, 1), (1, 0, 0), (0, 1, 0), (0, 0, 1)])
    grid = _f32(np.concatenate([special, lattice, rnd]))
    grid.setflags(write=False)
    return grid


def grid_for(function: str) -> np.ndarray:
    """The (N, 3) float32 inputs a lab function is graded on."""
    domain = FUNCTION_DOMAIN[function]
    if domain == "rgb":
        return rgb_grid()
    if domain == "channel":
        return channel_grid()
    if domain == "hls":
        return hls_grid()
    return xyz_grid()


# -- pictures for the report ----------------------------------------------------

PICTURE_WIDTH = 256


def picture_rgb() -> np.ndarray:
    """(112, 256, 3): four slices of the RGB cube (R across, G up; B = 0, 1/3, 2/3, 1),
    a fully saturated hue sweep 0..360 degrees and a grey ramp."""
    t = (np.arange(64) + 0.5) / 64.0
    r, g = np.meshgrid(t, t[::-1])
    slices = [np.stack([r, g, np.full_like(r, b)], axis=-1) for b in (0.0, 1 / 3, 2 / 3, 1.0)]
    cube = np.concatenate(slices, axis=1)
    hue = (np.arange(PICTURE_WIDTH) + 0.5) / PICTURE_WIDTH * 6.0  # sextants
    # Fully saturated colours of the hexagon, L = 0.5 (the HLS definition, by hand-free clipping).
    k = (np.array([5.0, 3.0, 1.0])[None, :] + hue[:, None]) % 6.0
    sweep = 1.0 - np.clip(np.minimum(k, 4.0 - k), 0.0, 1.0)
    sweep = np.repeat(sweep[None], 32, axis=0)
    grey = np.repeat(((np.arange(PICTURE_WIDTH) + 0.5) / PICTURE_WIDTH)[None, :, None], 16, axis=0).repeat(3, axis=2)
    return np.concatenate([cube, sweep, grey], axis=0).astype(np.float32)


def picture_channel() -> np.ndarray:
    """(144, 256, 3): a grey ramp 0..1 (32 rows) above the RGB picture."""
    ramp = (np.arange(PICTURE_WIDTH) + 0.5) / PICTURE_WIDTH
    grey = np.repeat(ramp[None, :, None], 32, axis=0).repeat(3, axis=2)
    return np.concatenate([grey, picture_rgb()], axis=0).astype(np.float32)


def picture_hls() -> np.ndarray:
    """(128, 256, 3) of (H, L, S): H from -360 to 720 degrees across, L up; S = 1 above, S = 0.5 below."""
    h = -360.0 + (np.arange(PICTURE_WIDTH) + 0.5) / PICTURE_WIDTH * 1080.0
    l = ((np.arange(64) + 0.5) / 64.0)[::-1]
    hh, ll = np.meshgrid(h, l)
    panels = [np.stack([hh, ll, np.full_like(hh, s)], axis=-1) for s in (1.0, 0.5)]
    return np.concatenate(panels, axis=0).astype(np.float32)


def cube_points(n: int = 9) -> np.ndarray:
    """The (n^3 - 1, 3) RGB lattice without black, for the chromaticity diagram."""
    pts = _lattice(np.arange(n) / (n - 1))
    return _f32(pts[1:])
