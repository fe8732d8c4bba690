"""Reference Phong shading vs the float64 NumPy oracle, pixel by pixel (docs/oracles.md).

The geometry probe gives, per pixel, the eye-space position and normal that
phong.frag receives; grader.compare.oracle.shade evaluates the contract's
equation there in float64 with the pixel's object's material.  The only
pixels left out are the oracle's own decision boundaries (terminator, spot
cone edge) and undefined values (pow(0, 0), normalize(0)).  No triangle-edge
or silhouette band is needed: the probe and phong.vert compute gl_Position
with the same arithmetic, so they rasterise identically, which the test
checks (same coverage, bit-identical depth).
"""
from __future__ import annotations

import numpy as np

from grader.compare.masks import dont_care_from_decisions
from grader.compare.oracle import shade

TOLERANCE = 1e-4  # float32 shader arithmetic vs float64; measured maxima are ~1e-5


def per_pixel_oracle(scene, probe):
    """Oracle colour and decision variables at every covered pixel."""
    shape = probe.object_id.shape
    colour = np.zeros(shape + (4,))
    terminator = np.full(shape, np.inf)
    cone_edge = np.full(shape, np.inf)
    undefined = np.zeros(shape, dtype=bool)
    for i, obj in enumerate(scene.objects):
        pixels = probe.object_id == i
        N = probe.normal[pixels].astype(np.float64)
        N /= np.linalg.norm(N, axis=-1, keepdims=True)  # phong.frag renormalises
        s = shade(probe.position[pixels].astype(np.float64), N, scene.lighting, obj.material)
        colour[pixels] = s.colour
        terminator[pixels] = s.terminator
        cone_edge[pixels] = s.cone_edge
        undefined[pixels] = s.undefined
    return colour, terminator, cone_edge, undefined


def test_phong_matches_numpy_oracle(scene_path, scene_cache, artifacts, figures):
    scene = scene_cache.scene(scene_path)
    reference = scene_cache.reference(scene_path, "phong")
    probe = scene_cache.probe(scene_path)

    # The probe rasterises exactly as the reference: no edge band is needed.
    assert np.array_equal(probe.coverage, reference.coverage), "probe and phong cover different pixels"
    assert np.array_equal(probe.depth, reference.depth), "probe and phong depths differ"
    covered = reference.coverage
    background = np.asarray(scene.background, dtype=np.float32)
    assert np.array_equal(reference.colour[~covered], np.broadcast_to(background, (int((~covered).sum()), 4)))

    expected, terminator, cone_edge, undefined = per_pixel_oracle(scene, probe)
    dont_care, _ = dont_care_from_decisions(terminator, cone_edge, undefined)
    dont_care &= covered
    none, never = np.full(terminator.shape, np.inf), np.zeros(terminator.shape, dtype=bool)
    reasons = {  # covered pixels per reason (each dilated by 1 pixel, as in the mask)
        "terminator": dont_care_from_decisions(terminator, none, never)[0],
        "cone-edge": dont_care_from_decisions(none, cone_edge, never)[0],
        "undefined": dont_care_from_decisions(none, none, undefined)[0],
    }
    reasons = {k: int((v & covered).sum()) for k, v in reasons.items()}
    compared = covered & ~dont_care
    error = np.abs(reference.colour.astype(np.float64) - expected).max(axis=-1)
    error[~covered] = 0.0
    worst = float(error[compared].max()) if compared.any() else 0.0
    worst_all = float(error[covered].max()) if covered.any() else 0.0
    over = int((error[compared] > TOLERANCE).sum())
    figures("numpy-phong", scene.name, max_diff=worst, max_diff_incl_dont_care=worst_all,
            compared=int(compared.sum()), dont_care=int(dont_care.sum()),
            **{f"dc_{k}": v for k, v in reasons.items()})

    artifacts.add("reference", reference.colour)
    artifacts.add("oracle", expected)
    artifacts.error_image("error", error, TOLERANCE, compared)
    artifacts.add("dont_care", dont_care.astype(np.float32))
    y, x = np.unravel_index(np.argmax(np.where(compared, error, -1.0)), error.shape)
    assert worst <= TOLERANCE, (
        f"{scene.name}: reference Phong differs from the float64 oracle by up to {worst:.3g} "
        f"(> {TOLERANCE:g}) on {over} of {int(compared.sum())} compared pixels; worst at (x={x}, y={y}): "
        f"reference {reference.colour[y, x].tolist()} oracle {expected[y, x].tolist()}; "
        f"images in {artifacts.folder}")
    assert compared.sum() > 0.5 * covered.sum(), f"{scene.name}: don't-care covers most of the object"
