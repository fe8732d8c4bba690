"""The float64 oracle at every pixel a reference drew, and the don't-care set it implies.

Grading (its comparison masks), the bench (the reference's own error) and the
oracle tests all ask the same two questions of a geometry probe (what the
rasteriser interpolated: eye-space position and normal, object and triangle
ids per pixel), so each is answered here once:

- ``shade_probe``: the lighting equation at each covered pixel, as phong.frag
  receives it (normals interpolated, uniforms as uploaded), and which pixels
  are don't-care (decisions on a boundary, undefined, degenerate triangles);
- ``corner_dont_care``: for the per-vertex programs, the triangles whose
  lighting decided something near a boundary at a corner that counts, as
  pixels through the probe's ids.

A probe is anything with the GeometryProbe arrays (``object_id``,
``primitive_id``, ``position``, ``normal``, ``coverage``): nothing here needs GL.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from ..model.scene import Scene
from .masks import degenerate_triangles, dont_care_from_decisions, triangle_values
from .oracle import shade


@dataclass(frozen=True)
class ProbeShading:
    """The oracle over a probe's pixels."""

    colour: np.ndarray  # (H, W, 4) float64, 0 where nothing was drawn
    dont_care: np.ndarray  # (H, W) bool, covered pixels only
    reasons: dict[str, int]  # reason -> pixels (terminator, cone-edge, undefined, near-undefined, degenerate)
    near_undefined: np.ndarray  # (H, W) float64, oracle.Shading.near_undefined (inf where nothing was drawn)


def eye_corners(positions: np.ndarray, view_model: np.ndarray) -> np.ndarray:
    """(3n, 3) triangle corners of a mesh in eye space, float64."""
    return positions.astype(np.float64) @ view_model[:3, :3].T + view_model[:3, 3]


def degenerate_by_object(meshes, view_models) -> list[np.ndarray]:
    """Per object, which triangles are (indistinguishable from) zero-area in eye space."""
    return [degenerate_triangles(eye_corners(m.positions, vm)) for m, vm in zip(meshes, view_models)]


def probe_dont_care(probe, terminator, cone_edge, undefined, near_undefined,
                    degenerate: Sequence[np.ndarray]) -> tuple[np.ndarray, dict[str, int]]:
    """The covered pixels whose decisions (per pixel, (H, W) each) are don't-care, with the
    pixels of degenerate triangles; and the pixel count per reason."""
    dont_care, reasons = dont_care_from_decisions(terminator, cone_edge, undefined, near_undefined=near_undefined)
    flat_triangles = triangle_values(probe.object_id, probe.primitive_id, degenerate)
    reasons["degenerate"] = int(flat_triangles.sum())
    return (dont_care | flat_triangles) & probe.coverage, reasons


def shade_probe(probe, scene: Scene, degenerate: Sequence[np.ndarray]) -> ProbeShading:
    """Shade every covered pixel of ``probe`` with ``scene`` (already as uploaded, its term
    isolated) the way phong.frag sees it, and mark don't-care."""
    shape = probe.object_id.shape
    colour = np.zeros(shape + (4,))
    terminator, cone = np.full(shape, np.inf), np.full(shape, np.inf)
    undefined, near = np.zeros(shape, dtype=bool), np.full(shape, np.inf)
    for i, obj in enumerate(scene.objects):
        px = probe.object_id == i
        if not px.any():
            continue
        s = shade(probe.position[px], probe.normal[px], scene.lighting, obj.material, interpolated_normals=True)
        colour[px], terminator[px], cone[px], undefined[px], near[px] = (s.colour, s.terminator, s.cone_edge,
                                                                         s.undefined, s.near_undefined)
    dont_care, reasons = probe_dont_care(probe, terminator, cone, undefined, near, degenerate)
    return ProbeShading(colour, dont_care, reasons, near)


def corner_dont_care(probe, corner_reasons: Sequence[dict[str, np.ndarray]], flat: bool
                     ) -> tuple[np.ndarray, dict[str, int]]:
    """Pixels of the triangles where a corner that counts is don't-care, and pixels per reason.

    ``corner_reasons`` holds, per object, reason -> (3n,) bool per triangle corner.
    Smooth (Gouraud) interpolation uses all three corners; flat shading only the
    provoking (last) one.  Pixels are found through the probe's object and
    triangle ids, which are exact because the probe rasterises like the references.
    """
    def per_triangle(corners) -> np.ndarray:
        per_corner = np.asarray(corners, dtype=bool).reshape(-1, 3)
        return per_corner[:, 2] if flat else per_corner.any(axis=1)

    names = list(dict.fromkeys(k for reasons in corner_reasons for k in reasons))
    masks = {name: triangle_values(probe.object_id, probe.primitive_id,
                                   [per_triangle(r[name]) if name in r else np.zeros(0, dtype=bool)
                                    for r in corner_reasons])
             for name in names}
    total = np.zeros(probe.object_id.shape, dtype=bool)
    for m in masks.values():
        total |= m
    return total, {k: int(v.sum()) for k, v in masks.items()}
