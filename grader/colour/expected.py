"""Expected values of the lab's functions, from Python's ``colorsys`` and ``colour-science``.

Nothing here writes a colour formula a second time: every value comes from
a library call on the float32 inputs (cast to float64).  The only additions
are the lab's conventions where they differ from the library's, each named:

* hue in degrees (``colorsys`` gives a fraction of a turn);
* luma with the lecture's Rec. 601 weights, taken from colour-science's
  ``WEIGHTS_YCBCR["ITU-R BT.601"]`` through its full-range ``RGB_to_YCbCr``;
* xyY of black: the contract (docs/colour-lab.md) wants the D65 white point
  chromaticity with Y = 0.  colour-science 0.4.4 and later return (0, 0, 0)
  there, older versions the white point; the contract's value is used, with
  the white point taken from ``colour.CCS_ILLUMINANTS``.

``graded(function, inputs)`` says which channels of which points are graded
(hue is not graded on and near the grey axis, see grid.HUE_MIN_CHROMA).

colour-science is not needed to grade (it is an oracle of the ``test`` extra, with scipy
about 250 MB of a student's install): its answers on every input set the package asks
for (the grids, the report's pictures, the chromaticity diagram's points; shipped.py
lists them) are computed once by scripts/colour_values.py and shipped in
reference_shaders/colour/expected-values.npz, which ``value`` reads first;
tests/colour/test_shipped_values.py recomputes every one from colour-science.  Inputs
outside that table are computed with colour-science where it is installed.

``expected`` keeps the rest of its answers (colorsys's, and colour-science's outside the
table) in the private disk cache (io/array_cache.py, folder ``colour/``), keyed by the
function, the exact input values, glgrade's code and colour-science's installed version.
"""
from __future__ import annotations

import colorsys
import hashlib
import warnings
from functools import lru_cache

import numpy as np

from ..io import array_cache
from ..model.errors import MissingExtraError
from .grid import HUE_MIN_CHROMA

# Output channels of each function and which of them is a hue in degrees.
CHANNELS = {
    "luminance": ("Y",),
    "rgb_to_cmy": ("C", "M", "Y"),
    "rgb_to_cmyk": ("C", "M", "Y", "K"),
    "rgb_to_hls": ("H", "L", "S"),
    "hls_to_rgb": ("R", "G", "B"),
    "srgb_to_linear": ("R", "G", "B"),
    "linear_to_srgb": ("R", "G", "B"),
    "linear_rgb_to_xyz": ("X", "Y", "Z"),
    "xyz_to_xyY": ("x", "y", "Y"),
}
HUE_CHANNEL = {"rgb_to_hls": 0}


def _colour():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            import colour
        except ImportError as exc:
            raise MissingExtraError("colour-science", "test", "these colour values (they are not among the ones "
                                    "shipped with glgrade)") from exc
    return colour


# The functions whose values come from colour-science (the HLS ones come from colorsys).
FROM_COLOUR_SCIENCE = ("luminance", "rgb_to_cmy", "rgb_to_cmyk", "srgb_to_linear", "linear_to_srgb",
                       "linear_rgb_to_xyz", "xyz_to_xyY")


def shipped_path():
    from ..io.locations import reference_dir

    return reference_dir() / "colour" / "expected-values.npz"


def input_key(function: str, inputs) -> str:
    """The shipped table's name of ``function`` on exactly these input values (any shape of (..., 3))."""
    x = np.ascontiguousarray(inputs).reshape(-1, 3)
    h = hashlib.sha256(f"{function}\n{x.dtype.str}\n{len(x)}\n".encode())
    h.update(x.tobytes())
    return f"{function}:{h.hexdigest()[:32]}"


@lru_cache(maxsize=1)
def shipped_table():
    """The shipped values (an open NpzFile), or None where the file is missing."""
    path = shipped_path()
    return np.load(path) if path.is_file() else None


def _shipped(function: str, inputs) -> np.ndarray | None:
    table = shipped_table() if function in FROM_COLOUR_SCIENCE else None
    if table is None:
        return None
    key = input_key(function, inputs)
    return np.array(table[key]) if key in table.files else None


def value(function: str, inputs) -> np.ndarray:
    """(N, C) float64 values of ``function`` on ``inputs``: shipped, else computed."""
    got = _shipped(function, inputs)
    if got is not None:
        return got
    return np.asarray(EXPECTED[function](inputs), dtype=np.float64).reshape(-1, len(CHANNELS[function]))


def diagram_points() -> dict[str, np.ndarray]:
    """The chromaticity diagram's fixed parts (xy): the CIE 1931 spectral locus, the sRGB primaries, D65."""
    table = shipped_table()
    if table is not None and "diagram:locus" in table.files:
        return {name: np.array(table[f"diagram:{name}"]) for name in ("locus", "primaries", "white")}
    return computed_diagram_points()


def computed_diagram_points() -> dict[str, np.ndarray]:
    colour = _colour()
    cmfs = colour.MSDS_CMFS["CIE 1931 2 Degree Standard Observer"]
    return {"locus": np.asarray(colour.XYZ_to_xy(cmfs.values), dtype=np.float64),
            "primaries": np.asarray(srgb_colourspace().primaries, dtype=np.float64), "white": d65_xy()}


def srgb_colourspace():
    return _colour().RGB_COLOURSPACES["sRGB"]


def d65_xy() -> np.ndarray:
    return np.asarray(
        _colour().CCS_ILLUMINANTS["CIE 1931 2 Degree Standard Observer"]["D65"], dtype=np.float64
    )


def _f64(x) -> np.ndarray:
    return np.asarray(x, dtype=np.float64).reshape(-1, 3)


def luminance(rgb) -> np.ndarray:
    colour = _colour()
    from colour.models import WEIGHTS_YCBCR

    ycc = colour.RGB_to_YCbCr(
        _f64(rgb), K=WEIGHTS_YCBCR["ITU-R BT.601"], in_legal=False, in_int=False, out_legal=False, out_int=False
    )
    return ycc[:, :1]


def rgb_to_cmy(rgb) -> np.ndarray:
    return _colour().RGB_to_CMY(_f64(rgb))


def rgb_to_cmyk(rgb) -> np.ndarray:
    colour = _colour()
    with np.errstate(invalid="ignore", divide="ignore"):  # colour sets black to (0, 0, 0, 1) itself
        return colour.CMY_to_CMYK(colour.RGB_to_CMY(_f64(rgb)))


_rgb_to_hls = np.vectorize(colorsys.rgb_to_hls, otypes=[float, float, float])
_hls_to_rgb = np.vectorize(colorsys.hls_to_rgb, otypes=[float, float, float])


def rgb_to_hls(rgb) -> np.ndarray:
    x = _f64(rgb)
    h, l, s = _rgb_to_hls(x[:, 0], x[:, 1], x[:, 2])
    return np.stack([h * 360.0, l, s], axis=-1)


def hls_to_rgb(hls) -> np.ndarray:
    x = _f64(hls)
    # colorsys takes any real hue as a fraction of a turn and wraps it itself.
    r, g, b = _hls_to_rgb(x[:, 0] / 360.0, x[:, 1], x[:, 2])
    return np.stack([r, g, b], axis=-1)


def srgb_to_linear(c) -> np.ndarray:
    return np.asarray(_colour().models.eotf_sRGB(_f64(c)), dtype=np.float64)


def linear_to_srgb(c) -> np.ndarray:
    return np.asarray(_colour().models.eotf_inverse_sRGB(_f64(c)), dtype=np.float64)


def linear_rgb_to_xyz(rgb) -> np.ndarray:
    return _colour().RGB_to_XYZ(_f64(rgb), srgb_colourspace(), apply_cctf_decoding=False)


def xyz_to_xyY(xyz) -> np.ndarray:
    x = _f64(xyz)
    with np.errstate(invalid="ignore", divide="ignore"):
        out = np.array(_colour().XYZ_to_xyY(x), dtype=np.float64).reshape(-1, 3)
    black = x.sum(axis=1) == 0.0
    out[black, :2] = d65_xy()  # the lab's convention (see the module docstring)
    out[black, 2] = 0.0
    return out


EXPECTED = {
    "luminance": luminance,
    "rgb_to_cmy": rgb_to_cmy,
    "rgb_to_cmyk": rgb_to_cmyk,
    "rgb_to_hls": rgb_to_hls,
    "hls_to_rgb": hls_to_rgb,
    "srgb_to_linear": srgb_to_linear,
    "linear_to_srgb": linear_to_srgb,
    "linear_rgb_to_xyz": linear_rgb_to_xyz,
    "xyz_to_xyY": xyz_to_xyY,
}


def _cache_key(function: str, inputs: np.ndarray) -> str:
    h = hashlib.sha256("\n".join([array_cache.FORMAT, "colour-expected", function, array_cache.package_stamp(),
                                   array_cache.distribution_stamp("colour", "colour-science"),
                                   inputs.dtype.str, repr(inputs.shape)]).encode())
    h.update(inputs.tobytes())
    return h.hexdigest()


def expected(function: str, inputs) -> np.ndarray:
    """(N, C) float64 expected outputs of ``function`` on ``inputs`` ((N, 3) or (..., 3))."""
    x = np.ascontiguousarray(inputs)
    channels = len(CHANNELS[function])
    got = _shipped(function, x)  # colour-science's, computed once (not worth a cache entry)
    if got is not None:
        return got
    key = _cache_key(function, x)
    hit = array_cache.load(key, {"out": ("float64", (None, channels))}, "colour")
    if hit is not None and len(hit["out"]) == x.size // 3:
        return np.array(hit["out"])
    out = value(function, x)
    array_cache.store(key, {"out": out}, "colour")
    return out


def graded(function: str, inputs) -> np.ndarray:
    """(N, C) bool: which channels of which points are graded.

    * rgb_to_hls: H only where max - min >= HUE_MIN_CHROMA; S where the colour
      is grey (S must be 0 there) or max - min >= HUE_MIN_CHROMA; L everywhere.
    * rgb_to_cmyk: C, M, Y not where 0 < max(R, G, B) < HUE_MIN_CHROMA (1 - K
      cancels in float32 there); black itself is graded; K everywhere.
    """
    x = _f64(inputs)
    mask = np.ones((len(x), len(CHANNELS[function])), dtype=bool)
    chroma = x.max(axis=1) - x.min(axis=1)
    if function == "rgb_to_hls":
        well = chroma >= HUE_MIN_CHROMA
        mask[:, 0] = well
        mask[:, 2] = well | (chroma == 0.0)
    elif function == "rgb_to_cmyk":
        mx = x.max(axis=1)
        mask[:, :3] = ~((mx > 0.0) & (mx < HUE_MIN_CHROMA))[:, None]
    return mask
