"""Which pixels a comparison looks at, and how leniently.

- *coverage* comes from depth: what each render drew at all.
- the *edge band* is the 1-pixel ring around every triangle edge and
  silhouette of the reference, where a rounding difference in the vertex
  transform may move an edge by a pixel; there a student pixel may match any
  reference pixel of its 3x3 neighbourhood.
- the *don't-care* set is where the reference's own decision variables sit
  on a boundary (terminator, spot-cone edge) or its value is undefined
  (pow(0,0), normalize(0), 1/0) or nearly so (a normalize() of a vector that
  cancelled down to almost nothing), and the pixels of triangles too thin for
  float32 to tell from zero-area ones; see oracle.py and docs/extreme.md.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# Distances to a decision boundary below which a pixel is don't-care.  They
# are far above the float32 rounding of the inputs (~1e-6, measured as the
# largest |n.l| difference between equivalent vertex transforms) so that an
# equivalent formulation can never land on the other side of a boundary
# outside the set.  See docs/thresholds.md.
TERMINATOR_EPS = 2e-3
CONE_EPS = 2e-3
# The same margin for the distance to an undefined pow/normalize (oracle.py's
# ``near_undefined``, a ratio |x| / (size of what x was computed from)): a
# relative input difference of 1e-6 turns a direction by at most 1e-6 / 2e-3 =
# 5e-4 rad outside the set, well inside the grading thresholds.  pow(x, 0) for
# shininess 0 jumps at n.h = 0, a boundary like the terminator, with the same eps.
NEAR_UNDEFINED_EPS = 2e-3
# A triangle is degenerate when its height (twice its area over its longest edge)
# is at most this times the largest |corner|: float32 corners carry a rounding of
# about u |P| (u = 6e-8) per transform, so such a triangle cannot be told from a
# zero-area one (16 u: four roundings, a margin of four), and the rasteriser's
# barycentrics on the pixel or two it may still cover are arbitrary.
DEGENERATE_EPS = 1e-6


def neighbourhood(arr: np.ndarray, op=np.max, radius: int = 1, fill=None) -> np.ndarray:
    """3x3 (radius 1) max/min/any of a 2-D array or of the leading 2 axes of an (H, W, C) array."""
    h, w = arr.shape[:2]
    pad = [(radius, radius), (radius, radius)] + [(0, 0)] * (arr.ndim - 2)
    if fill is None:
        padded = np.pad(arr, pad, mode="edge")
    else:
        padded = np.pad(arr, pad, mode="constant", constant_values=fill)
    stack = [
        padded[dy : dy + h, dx : dx + w]
        for dy in range(2 * radius + 1)
        for dx in range(2 * radius + 1)
    ]
    return op(np.stack(stack), axis=0)


def dilate(mask: np.ndarray, radius: int = 1) -> np.ndarray:
    return neighbourhood(mask, np.any, radius, fill=False)


def edge_band(object_id: np.ndarray, primitive_id: np.ndarray, faceted_objects=()) -> np.ndarray:
    """Pixels where a rounding difference in the vertex transform can change the colour:
    the ring around silhouettes and object boundaries, and around every triangle of
    the objects in ``faceted_objects`` (flat shading or per-face normals, whose
    colour steps at each triangle edge).  Smooth shading is continuous across a
    shared edge, so there an edge moved by rounding changes nothing and the
    pixels are compared one to one.
    """
    oid = object_id.astype(np.int64)
    band = neighbourhood(oid, np.max) != neighbourhood(oid, np.min)
    faceted = np.isin(object_id, list(faceted_objects))
    if faceted.any():
        key = oid * (1 << 32) + primitive_id.astype(np.int64)
        tri_edges = neighbourhood(key, np.max) != neighbourhood(key, np.min)
        band |= tri_edges & dilate(faceted)
    return band


def degenerate_triangles(corners: np.ndarray) -> np.ndarray:
    """(3n, 3) triangle corners (eye space) -> (n,) bool: zero-area or indistinguishable from it.

    Zero-area triangles draw nothing, exactly; but after float32 rounding of the
    transforms one may cover a pixel or two (seen at 1024 pixels wide), where the
    interpolated values are extrapolations without meaning, so those pixels are
    don't-care (reason "degenerate").  Ordinary thin triangles are far above the
    threshold (the scenes' others have heights of 1e-2 of their distance or more);
    the 1e-4 : 1 : 1e4 board's far slivers, 1e-4 high at 1e4 units, are flagged,
    rightly, and cover no pixel.
    """
    p = np.asarray(corners, dtype=np.float64).reshape(-1, 3, 3)
    area2 = np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=-1)
    longest = np.sqrt(np.max([np.sum((p[:, (i + 1) % 3] - p[:, i]) ** 2, axis=-1) for i in range(3)], axis=0))
    size = np.linalg.norm(p, axis=-1).max(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        height = np.where(longest > 0.0, area2 / longest, 0.0)
    return height <= DEGENERATE_EPS * size


def triangle_values(object_id: np.ndarray, primitive_id: np.ndarray, per_object: list[np.ndarray],
                    fill=False) -> np.ndarray:
    """Per-triangle values (``per_object``: (n_i,) per object) spread over the triangles' pixels
    by the probe's ids; ``fill`` elsewhere.  With booleans: the pixels of the flagged triangles."""
    dtype = np.result_type(*per_object) if per_object else bool
    out = np.full(object_id.shape, fill, dtype=dtype)
    for i, values in enumerate(per_object):
        px = object_id == i
        if px.any() and np.size(values) and (values.dtype != bool or values.any()):
            out[px] = values[primitive_id[px]]
    return out


@dataclass
class CompareMasks:
    """Everything about the reference that a comparison needs, computed once per scene."""

    coverage: np.ndarray  # (H, W) bool, the reference drew here
    band: np.ndarray  # (H, W) bool, triangle-edge / silhouette band
    dont_care: np.ndarray  # (H, W) bool
    dont_care_reasons: dict[str, int]  # reason -> pixel count, for the report
    silhouette: np.ndarray = None  # (H, W) bool, 1-pixel ring around the coverage (derived)

    def __post_init__(self):
        if self.silhouette is None:
            self.silhouette = dilate(self.coverage) & dilate(~self.coverage)

    @property
    def interior(self) -> np.ndarray:
        return self.coverage & ~self.dont_care


def dont_care_from_decisions(terminator, cone_edge, undefined, dilate_px: int = 1, near_undefined=None):
    """Pixel masks from the oracle's decision variables, each dilated by ``dilate_px``.

    ``undefined`` is oracle.Shading.undefined (exact or near-undefined); given
    ``near_undefined`` too, the near-only points are counted apart, as
    "near-undefined", so a report can tell "GLSL leaves it undefined" from
    "float32 cannot resolve it".
    """
    undefined = np.asarray(undefined, dtype=bool)
    reasons = {
        "terminator": terminator < TERMINATOR_EPS,
        "cone-edge": cone_edge < CONE_EPS,
        "undefined": undefined,
    }
    if near_undefined is not None:
        near = np.asarray(near_undefined)
        only_near = (near > 0.0) & (near < NEAR_UNDEFINED_EPS)
        reasons["undefined"] = undefined & ~only_near
        reasons["near-undefined"] = only_near
    reasons = {k: dilate(v, dilate_px) if dilate_px else v for k, v in reasons.items()}
    total = np.zeros_like(reasons["undefined"])
    for v in reasons.values():
        total |= v
    return total, {k: int(v.sum()) for k, v in reasons.items()}
