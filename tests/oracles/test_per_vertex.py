"""Reference Gouraud and flat shading vs float64 per-vertex lighting (docs/oracles.md).

Every triangle corner is lit in NumPy (P = VM @ position, N =
normalize(Nmatrix @ normal), the matrices of grader.model.matrices, the
object's material); the grader's vertex_colour program rasterises those
colours smoothly or with the flat qualifier, and the result must match
gouraud.vert / flat.vert.  Triangles where a corner that matters (all three
for smooth, the provoking last one for flat) sits near a decision boundary
are don't-care; the probe's object and primitive ids map them to pixels.
"""
from __future__ import annotations

import numpy as np
import pytest

TOLERANCE = 1e-4


@pytest.mark.parametrize("shading", ["gouraud", "flat"])
def test_per_vertex_lighting_matches_reference(scene_path, shading, scene_cache, artifacts, figures):
    flat = shading == "flat"
    scene = scene_cache.scene(scene_path)
    reference = scene_cache.reference(scene_path, shading)
    probe = scene_cache.probe(scene_path)
    shading_per_object = scene_cache.vertex_shading(scene_path)
    numpy_image = scene_cache.renderer(scene_path).render_vertex_colours(
        [vs.colour for vs in shading_per_object], flat=flat)

    # Same vertex transform in all three programs: the same pixels, triangle for triangle.
    assert np.array_equal(numpy_image.coverage, reference.coverage), "vertex_colour and reference cover different pixels"
    assert np.array_equal(numpy_image.depth, reference.depth), "vertex_colour and reference depths differ"
    assert np.array_equal(probe.coverage, reference.coverage), "probe and reference cover different pixels"

    covered = reference.coverage
    dont_care, reasons = scene_cache.triangle_dont_care(scene_path, flat)
    compared = covered & ~dont_care
    error = np.abs(reference.colour.astype(np.float64) - numpy_image.colour).max(axis=-1)
    error[~covered] = 0.0
    worst = float(error[compared].max()) if compared.any() else 0.0
    worst_all = float(error[covered].max()) if covered.any() else 0.0
    corners = sum(len(vs.near_boundary) for vs in shading_per_object)
    near = sum(int(vs.near_boundary.sum()) for vs in shading_per_object)
    figures(f"per-vertex-{shading}", scene.name, max_diff=worst, max_diff_incl_dont_care=worst_all,
            compared=int(compared.sum()), dont_care=int(dont_care.sum()),
            corners_near_boundary=f"{near}/{corners}",
            **{f"dc_{k}": v for k, v in reasons.items()})

    artifacts.add("reference", reference.colour)
    artifacts.add("numpy_per_vertex", numpy_image.colour)
    artifacts.error_image("error", error, TOLERANCE, compared)
    artifacts.add("dont_care", dont_care.astype(np.float32))
    y, x = np.unravel_index(np.argmax(np.where(compared, error, -1.0)), error.shape)
    assert worst <= TOLERANCE, (
        f"{scene.name} ({shading}): reference differs from float64 per-vertex lighting by up to "
        f"{worst:.3g} (> {TOLERANCE:g}) on {int((error[compared] > TOLERANCE).sum())} of "
        f"{int(compared.sum())} compared pixels; worst at (x={x}, y={y}) object "
        f"{probe.object_id[y, x]} triangle {probe.primitive_id[y, x]}: reference "
        f"{reference.colour[y, x].tolist()} numpy {numpy_image.colour[y, x].tolist()}; "
        f"images in {artifacts.folder}")
    assert compared.sum() > 0.5 * covered.sum(), f"{scene.name}: don't-care covers most of the object"
