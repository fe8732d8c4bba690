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

from dataclasses import replace

import numpy as np
import pytest

from grader.compare.masks import dont_care_from_decisions
from grader.compare.oracle import shade
from grader.io.scenes import list_scenes
from grader.model.interface import course_spot
from grader.model.spots import SPOT_FALLOFFS, inner_cutoff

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
    compare_with_oracle(scene_path, scene_cache, artifacts, figures)


def compare_with_oracle(scene_path, scene_cache, artifacts, figures, oracle="numpy-phong", allowance=0.0):
    """The reference's Phong render of the scene (a file's, or one registered in the cache)
    against the oracle, each compared pixel within TOLERANCE plus its ``allowance`` (a number,
    or one per pixel); returns the render and the compared pixels."""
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
    limit = TOLERANCE + np.broadcast_to(np.asarray(allowance, dtype=np.float64), error.shape)
    worst = float(error[compared].max()) if compared.any() else 0.0
    worst_all = float(error[covered].max()) if covered.any() else 0.0
    over = int((error[compared] > limit[compared]).sum())
    figures(oracle, scene.name, max_diff=worst, max_diff_incl_dont_care=worst_all,
            compared=int(compared.sum()), dont_care=int(dont_care.sum()),
            **{f"dc_{k}": v for k, v in reasons.items()})

    artifacts.add("reference", reference.colour)
    artifacts.add("oracle", expected)
    artifacts.error_image("error", error, TOLERANCE, compared)
    artifacts.add("dont_care", dont_care.astype(np.float32))
    y, x = np.unravel_index(np.argmax(np.where(compared, error - limit, -np.inf)), error.shape)
    assert over == 0, (
        f"{scene.name}: reference Phong differs from the float64 oracle by more than its limit on {over} of "
        f"{int(compared.sum())} compared pixels (up to {worst:.3g}; {TOLERANCE:g} where no allowance); worst at "
        f"(x={x}, y={y}), limit {limit[y, x]:.3g}: reference {reference.colour[y, x].tolist()} oracle "
        f"{expected[y, x].tolist()}; images in {artifacts.folder}")
    assert compared.sum() > 0.5 * covered.sum(), f"{scene.name}: don't-care covers most of the object"
    return reference, compared


# The scenes whose spots a course's fade is tried on: one spot alone on a floor, and one
# beside a directional and a point light (the fade of light 2 of three: the uniform arrays
# are indexed by the light).
SPOT_SCENES = ("spotlight-plane", "multi-light")
COURSE_FADES = [name for name, f in SPOT_FALLOFFS.items() if not f.reference]
# GLSL leaves acos's precision to the driver, and llvmpipe's is a polynomial: measured up to
# 3.4e-5 rad off on [cos(25 degrees), 1] (a full-screen pass of acos(x) against float64).
# A fade linear in the angle divides that by the band's width, so there (and that near its
# edges) the reference may be off by it, times 2: the diffuse and specular it fades, each <= 1.
ACOS_ERROR = 3.5e-5


def _spot_angles(probe, light) -> np.ndarray:
    """The angle in radians between ``light``'s spot direction and each pixel (eye space)."""
    to_light = np.asarray(light.position[:3], dtype=np.float64) - probe.position.astype(np.float64)
    to_light /= np.maximum(np.linalg.norm(to_light, axis=-1, keepdims=True), 1e-30)
    direction = np.asarray(light.spot_direction, dtype=np.float64)
    return np.arccos(np.clip(to_light @ -(direction / np.linalg.norm(direction)), -1.0, 1.0))


@pytest.mark.parametrize("falloff", COURSE_FADES)
@pytest.mark.parametrize("name", SPOT_SCENES)
def test_phong_fades_a_course_s_spot_as_the_numpy_model(name, falloff, scene_cache, artifacts, figures):
    """The reference given a course's fall-off (model/spots.py's GLSL, written into it by
    io/shaders.py) draws the fade that the model's NumPy gives, pixel by pixel; and the fade
    is really there: pixels between the cones, and pixels where the render differs from
    OpenGL's spot by far more than the tolerance."""
    path = next(p for p in list_scenes() if p.stem == name)
    scene = scene_cache.scene(path)
    model = SPOT_FALLOFFS[falloff]
    lights = tuple(course_spot(model, light) if light.kind == "spot" else light for light in scene.lighting.lights)
    spot = next(light for light in lights if light.kind == "spot")
    key = scene_cache.register(f"{name}+{falloff}", replace(scene, name=f"{name}+{falloff}",
                                                            lighting=replace(scene.lighting, lights=lights)))
    angle = _spot_angles(scene_cache.probe(path), spot)
    outer, inner = np.radians(spot.spot_cutoff), np.radians(inner_cutoff(spot))
    allowance = 0.0
    if "acos(" in model.glsl:
        near_band = (angle > inner - 2 * ACOS_ERROR) & (angle < outer + 2 * ACOS_ERROR)
        allowance = np.where(near_band, 2 * ACOS_ERROR / (outer - inner), 0.0)
    reference, compared = compare_with_oracle(key, scene_cache, artifacts, figures, "numpy-phong-fades", allowance)

    opengl = scene_cache.reference(path, "phong")
    differs = np.abs(reference.colour.astype(np.float64) - opengl.colour).max(axis=-1) > 100 * TOLERANCE
    assert (differs & compared).sum() > 100, f"{name}+{falloff}: drawn as OpenGL's spot"
    if model.inner_cone:
        between = int((compared & (angle > inner + 0.01) & (angle < outer - 0.01)).sum())
        assert between > 100, f"{name}+{falloff}: only {between} compared pixels between the cones"
